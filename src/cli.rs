//! The offline subcommands: `effort`, `fit`, `sweep`, `compare`, `solve`, `verify`,
//! `healthcheck`. Each prints to stdout — this is the CLI, not the service path — and goes
//! through the same use cases (`app`) the HTTP handlers use, so an offline answer and an API
//! answer cannot differ.

use std::fmt::Write as _;

use crate::app::datasets::{coefficients_of, dataset};
use crate::app::effort::{evaluate, parse_method, EffortInput, EffortResponse};
use crate::app::startup::offline_registry;
use crate::app::AppError;
use crate::config::{EffortArgs, FitArgs};
use crate::dataset::paper::paper_dataset;
use crate::dataset::Dataset;

/// `elbow-effort effort …`: the answer `GET /effort` would give, as a table or as its JSON.
pub fn effort(args: &EffortArgs) -> Result<String, String> {
    let registry = offline_registry().map_err(|e| e.to_string())?;
    let input = EffortInput {
        muscle: &args.muscle,
        angle_deg: args.angle,
        load_n: args.load,
        mass_kg: args.mass_kg,
        dataset: args.dataset.as_deref(),
        method: parse_method(&args.method).map_err(describe_app_error)?,
        include_forearm: !args.no_forearm,
        extrapolate: args.extrapolate,
    };
    let answer = input
        .validate()
        .and_then(|request| evaluate(&registry, &request))
        .map_err(describe_app_error)?;
    if args.json {
        return serde_json::to_string_pretty(&answer).map_err(|e| e.to_string());
    }
    let efforts = match answer {
        EffortResponse::One(one) => vec![one],
        EffortResponse::Group(group) => group.results,
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<16} {:>9} {:>21} {:>8} {:>9} {:>8}",
        "muscle", "effort N", "95% band N", "W N", "Fmax N", "of Fmax"
    );
    for e in &efforts {
        let _ = writeln!(
            out,
            "{:<16} {:>9.1} {:>21} {:>8.1} {:>9.1} {:>7.1}%{}",
            e.muscle.id(),
            e.effort_n,
            format!("[{:.1}, {:.1}]", e.ci95_n[0], e.ci95_n[1]),
            e.wrist_equivalent_load_n,
            e.fmax_n,
            100.0 * e.utilization,
            if e.extrapolated {
                "  (extrapolated)"
            } else {
                ""
            },
        );
    }
    if let Some(first) = efforts.first() {
        let _ = write!(
            out,
            "dataset {}, method {}, angle {}°, load {} N",
            first.dataset,
            first.method.name(),
            first.angle_deg,
            first.load_n
        );
    }
    Ok(out)
}

fn describe_app_error(err: AppError) -> String {
    match err.valid() {
        Some(valid) => format!("{err} (valid: {})", valid.join(", ")),
        None => err.to_string(),
    }
}

/// `elbow-effort fit …`: Table 3's layout — coefficients, their 95% bounds beneath, SSE, R², RMSE.
pub fn fit(args: &FitArgs) -> Result<String, String> {
    let registry = offline_registry().map_err(|e| e.to_string())?;
    let dataset = dataset(&registry, Some(&args.dataset)).map_err(describe_app_error)?;
    if args.json {
        return serde_json::to_string_pretty(&coefficients_of(&dataset)).map_err(|e| e.to_string());
    }
    Ok(table3_layout(&dataset))
}

/// Renders every muscle's curve as the paper's Table 3 does.
pub fn table3_layout(dataset: &Dataset) -> String {
    let max_degree = dataset
        .fits
        .values()
        .map(|f| f.curve.degree)
        .max()
        .unwrap_or(0);
    let width = 25;
    let mut out = String::new();
    let _ = write!(out, "{:<16}", "Muscle");
    for i in 0..=max_degree {
        let _ = write!(out, "{:>width$}", format!("a{i}"));
    }
    let _ = writeln!(out, "{:>9}{:>7}{:>8}", "SSE", "R2", "RMSE");
    for (muscle, fit) in &dataset.fits {
        let c = &fit.curve;
        let _ = write!(out, "{:<16}", muscle.display_name());
        for i in 0..=max_degree {
            let cell = c.coefficients.get(i).map(|&a| sig4(a)).unwrap_or_default();
            let _ = write!(out, "{cell:>width$}");
        }
        let s = c.statistics;
        let _ = writeln!(out, "{:>9}{:>7.3}{:>8}", sig4(s.sse), s.r2, sig4(s.rmse));
        let _ = write!(out, "{:<16}", "");
        for i in 0..=max_degree {
            let cell = c
                .ci95
                .get(i)
                .map(|[lo, hi]| format!("({}, {})", sig4(*lo), sig4(*hi)))
                .unwrap_or_default();
            let _ = write!(out, "{cell:>width$}");
        }
        out.push('\n');
    }
    let _ = write!(
        out,
        "Curves of α in degrees at W = {} N; 95% bounds beneath each coefficient (Student t, n − p dof).",
        dataset.info.load_model.reference_load_n
    );
    out
}

/// A number to 4 significant figures the way MATLAB's short-g format prints it.
pub fn sig4(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let exponent = v.abs().log10().floor() as i32;
    if (-4..=3).contains(&exponent) {
        let decimals = (3 - exponent).max(0) as usize;
        let text = format!("{v:.decimals$}");
        if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        }
    } else {
        let mantissa = v / 10f64.powi(exponent);
        let m = format!("{mantissa:.3}");
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{exponent:+03}")
    }
}

/// `elbow-effort sweep`: the FE sweep offline, with a progress bar on a terminal.
pub fn sweep(args: &crate::config::SweepArgs) -> Result<String, String> {
    use crate::model::file::JointModel;
    use crate::sweep::{run, SweepSettings};

    let file = match &args.model {
        Some(path) => crate::model::ModelFile::load(path).map_err(|e| e.to_string())?,
        None => crate::model::ModelFile::default_model(),
    };
    let mut settings = SweepSettings::of_model(&file);
    if let Some(h) = args.h {
        crate::model::file::check_h(h).map_err(|e| e.to_string())?;
        settings.h_mm = h;
    }
    if let Some(angles) = &args.angles {
        settings.angles_deg = angles.clone();
    }
    if let Some(joint) = args.joint {
        settings.joint = match joint {
            crate::config::JointArg::Hinge => JointModel::Hinge,
            crate::config::JointArg::CartilageTies => JointModel::CartilageTies,
        };
    }
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {percent:>3}% {msg}",
        )
        .map_err(|e| e.to_string())?,
    );
    let progress = |stage: &str, fraction: f64| -> Result<(), String> {
        bar.set_message(stage.to_string());
        bar.set_position((fraction * 1000.0) as u64);
        Ok(())
    };
    let result = run(&file, &settings, &progress).map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    if let Some(out) = &args.out {
        let text = crate::dataset::fe::fixture_json(&result).map_err(|e| e.to_string())?;
        crate::dataset::fe::write_atomically(out, &text)
            .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    }
    if args.json {
        return serde_json::to_string_pretty(&result).map_err(|e| e.to_string());
    }
    Ok(sweep_table(&result))
}

/// The sweep as a table: forces per angle and muscle, then statics and timings.
fn sweep_table(r: &crate::sweep::SweepResult) -> String {
    let mut out = String::new();
    let muscles: Vec<crate::muscles::Muscle> = {
        let mut m: Vec<_> = r.rows.iter().map(|row| row.muscle).collect();
        m.sort();
        m.dedup();
        m
    };
    let _ = write!(out, "{:>6}", "angle");
    for m in &muscles {
        let _ = write!(out, "{:>17}", m.id());
    }
    let _ = writeln!(out, "{:>13}{:>13}", "muscle share", "wrist |u| mm");
    for &angle in &r.settings.angles_deg {
        for group in crate::muscles::MuscleGroup::ALL {
            let Some(solve) = r
                .solves
                .iter()
                .find(|s| s.angle_deg == angle && s.load_case == group)
            else {
                continue;
            };
            let _ = write!(out, "{angle:>6}");
            for m in &muscles {
                let cell = r
                    .rows
                    .iter()
                    .find(|row| {
                        row.angle_deg == angle && row.muscle == *m && row.load_case == group
                    })
                    .map(|row| format!("{:.1} N / {:.0} mm", row.force_n, row.length_mm))
                    .unwrap_or_default();
                let _ = write!(out, "{cell:>17}");
            }
            let u = solve.wrist_displacement_mm;
            let _ = writeln!(
                out,
                "{:>12.4}{:>13.2}",
                solve.muscle_moment_nmm / solve.external_moment_nmm,
                (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt()
            );
        }
    }
    let t = r.timings;
    let _ = write!(
        out,
        "mesh h = {} mm: {} nodes, {} tet10 ({} over the 0.6 Jacobian limit); joint {:?}; \
         meshing {:.2} s, factorizing {:.2} s, solving {:.3} s, recovering {:.2} s, total {:.2} s",
        r.mesh.h_mm,
        r.mesh.nodes,
        r.mesh.tet10_elements,
        r.mesh.elements_over_quality_limit,
        r.settings.joint,
        t.meshing_s,
        t.factorizing_s,
        t.solving_s,
        t.recovering_s,
        t.total_s
    );
    out
}

/// `elbow-effort compare`: our sweep beside the paper's Table 2 — force and length of the five
/// muscles the paper reports at its 13 angles, with the differences — as a Markdown table.
pub fn compare(args: &crate::config::CompareArgs) -> Result<String, String> {
    let text = match &args.sweep {
        Some(path) => std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?,
        None => crate::dataset::fe::FE_FIXTURE_JSON.to_string(),
    };
    let fixture: crate::dataset::fe::FeFixture =
        serde_json::from_str(&text).map_err(|e| format!("not a sweep file: {e}"))?;
    let ours = &fixture.sweep;
    let paper = paper_dataset().map_err(|e| e.to_string())?;
    let mut out = String::new();
    let muscles = &paper.info.muscles;
    let _ = write!(out, "| α (°) |");
    for m in muscles {
        let _ = write!(
            out,
            " {} force N: ours / paper (Δ) | length mm: ours / paper (Δ) |",
            m.display_name()
        );
    }
    out.push('\n');
    let _ = writeln!(out, "|---|{}", "---|---|".repeat(muscles.len()));
    for &angle in &paper.info.angles_deg {
        let _ = write!(out, "| {angle} |");
        for m in muscles {
            let theirs = paper
                .rows
                .iter()
                .find(|r| r.muscle == *m && r.angle_deg == angle);
            let mine = ours
                .rows
                .iter()
                .find(|r| r.muscle == *m && r.angle_deg == angle);
            match (mine, theirs) {
                (Some(a), Some(b)) => {
                    let _ = write!(
                        out,
                        " {:.0} / {:.0} ({:+.0}) | {:.0} / {:.0} ({:+.0}) |",
                        a.force_n,
                        b.force_n,
                        a.force_n - b.force_n,
                        a.length_mm,
                        b.length_mm,
                        a.length_mm - b.length_mm
                    );
                }
                _ => out.push_str(" – | – |"),
            }
        }
        out.push('\n');
    }
    let _ = write!(
        out,
        "\nOurs: {} (h = {} mm, {:?} joint, {} N at the wrist with gravity). Paper: Table 2 (150 N \"including forearm mass\").",
        ours.model_name, ours.settings.h_mm, ours.settings.joint, ours.settings.load_n
    );
    Ok(out)
}

/// `elbow-effort solve`: one FE solve in the foreground, as `POST /solve` would run it.
pub fn solve(args: &crate::config::SolveArgs) -> Result<String, String> {
    use crate::app::jobs::{solve_now, Direction, JobLimits, ModelOverrides, SolveRequest};
    let direction = match args.direction.as_str() {
        "down" => Direction::Down,
        "up" => Direction::Up,
        "both" => Direction::Both,
        other => return Err(format!("--direction is down, up or both, got {other}")),
    };
    let model: Option<ModelOverrides> = match &args.model {
        Some(text) => Some(serde_json::from_str(text).map_err(|e| format!("--model: {e}"))?),
        None => None,
    };
    let request = SolveRequest {
        angle: args.angle,
        angles: args.angles.clone(),
        load: Some(args.load),
        direction: Some(direction),
        h: args.h,
        model,
    };
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {bar:40} {percent:>3}% {msg}",
        )
        .map_err(|e| e.to_string())?,
    );
    let progress = |stage: &str, fraction: f64| -> Result<(), String> {
        bar.set_message(stage.to_string());
        bar.set_position((fraction * 1000.0) as u64);
        Ok(())
    };
    let (result, vtu) =
        solve_now(&request, &JobLimits::default(), &progress).map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    if let (Some(path), Some(bytes)) = (&args.vtu, vtu) {
        std::fs::write(path, bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    if args.json {
        return serde_json::to_string_pretty(&result).map_err(|e| e.to_string());
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:>6} {:<10} {:<16} {:>10} {:>10} {:>12}",
        "angle", "case", "muscle", "force N", "length mm", "arm mm/rad"
    );
    for r in &result.rows {
        let _ = writeln!(
            out,
            "{:>6} {:<10} {:<16} {:>10.2} {:>10.1} {:>12.2}{}",
            r.angle_deg,
            r.load_case.id(),
            r.muscle.id(),
            r.force_n,
            r.length_mm,
            r.moment_arm_mm,
            if r.slack { "  (slack)" } else { "" }
        );
    }
    for b in &result.balance {
        let _ = writeln!(
            out,
            "{}° {}: external {:.0} N·mm = muscles {:.0} + joint {:.0}; joint reaction {:?} N; max von Mises {:?} MPa",
            b.angle_deg,
            b.load_case.id(),
            b.external_moment_nmm,
            b.muscle_moment_nmm,
            b.joint_moment_nmm,
            b.joint_reaction_n.map(|v| (v * 10.0).round() / 10.0),
            b.max_von_mises_mpa.iter().map(|(k, v)| format!("{k} {v:.1}")).collect::<Vec<_>>()
        );
    }
    let _ = write!(
        out,
        "mesh {} nodes at h = {} mm; total {:.2} s",
        result.mesh.nodes, result.mesh.h_mm, result.timings.total_s
    );
    Ok(out)
}

/// `elbow-effort verify`: the FE verification cases (the same functions the tests assert on);
/// an error — so a non-zero exit — when any fails, with the report still printed.
pub fn verify(args: &crate::config::VerifyArgs) -> Result<String, String> {
    let report = crate::fem::verification::run_all();
    let text = if args.json {
        serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?
    } else {
        crate::fem::verification::render_table(&report)
    };
    if report.all_passed() {
        Ok(text)
    } else {
        Err(format!("{text}\nverification failed"))
    }
}

/// `elbow-effort healthcheck`: a plain HTTP/1.1 GET over a TCP socket, so the container image
/// needs neither a shell nor curl. Ok when the status is 200.
pub fn healthcheck(args: &crate::config::HealthcheckArgs) -> Result<String, String> {
    use std::io::{Read, Write};
    use std::net::{TcpStream, ToSocketAddrs};
    use std::time::Duration;

    let url = args
        .url
        .clone()
        .unwrap_or_else(|| format!("http://127.0.0.1:{}/healthz", args.port));
    let rest = url
        .strip_prefix("http://")
        .ok_or_else(|| format!("only http:// URLs are probed, got {url}"))?;
    let (authority, path) = match rest.find('/') {
        Some(i) => (&rest[..i], &rest[i..]),
        None => (rest, "/"),
    };
    let timeout = Duration::from_secs(args.timeout_secs.max(1));
    let address = authority
        .to_socket_addrs()
        .map_err(|e| format!("cannot resolve {authority}: {e}"))?
        .next()
        .ok_or_else(|| format!("{authority} resolves to no address"))?;
    let mut stream = TcpStream::connect_timeout(&address, timeout)
        .map_err(|e| format!("cannot connect to {authority}: {e}"))?;
    stream
        .set_read_timeout(Some(timeout))
        .map_err(|e| e.to_string())?;
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {authority}\r\nConnection: close\r\n\r\n"
    )
    .map_err(|e| e.to_string())?;
    let mut head = [0u8; 64];
    let n = stream
        .read(&mut head)
        .map_err(|e| format!("no answer from {url}: {e}"))?;
    let status_line = String::from_utf8_lossy(&head[..n]);
    let status = status_line.split_whitespace().nth(1).unwrap_or("");
    if status == "200" {
        Ok(String::new())
    } else {
        Err(format!(
            "{url} answered {}",
            status_line.lines().next().unwrap_or("nothing")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::sig4;

    #[test]
    fn sig4_prints_like_matlab_short_g() {
        assert_eq!(sig4(-2323.04), "-2323");
        assert_eq!(sig4(136.6012), "136.6");
        assert_eq!(sig4(-2.70001), "-2.7");
        assert_eq!(sig4(0.0257912), "0.02579");
        assert_eq!(sig4(2.1162e-7), "2.116e-07");
        assert_eq!(sig4(-13800.4), "-1.38e+04");
        assert_eq!(sig4(12431.0), "1.243e+04");
        assert_eq!(sig4(-2.692e-5), "-2.692e-05");
        assert_eq!(sig4(-0.0001193), "-0.0001193");
    }
}
