//! The offline subcommands: `effort`, `batch`, `limits`, `capacity`, `fit`, `sweep`, `compare`,
//! `solve`, `verify` and `healthcheck`. Each maps its flags to the application's input, calls
//! the same use case the HTTP handlers call — so an offline answer and an API answer cannot differ — and renders what
//! comes back as text or JSON for stdout; a refusal is a [`CliError`] with its exit code.
//!
//! - [`render`] — the tables.
//! - [`error`] — [`CliError`].
//! - [`healthcheck`] — the shell-free probe of a running service.
//!
//! Depends on: `config` (the clap types), `app` (every use case) and the answer types of
//! `dataset`, `model`, `sweep` and `muscles`. Never on `http`.

pub mod error;
pub mod healthcheck;
pub mod render;

use std::io::Read as _;
use std::time::Duration;

use crate::app::batch::{csv_answer, read_batch, BatchInput, SettingsGiven};
use crate::app::capacity::{capacity as capacity_of, CapacityInput};
use crate::app::compare::{compare_with_paper, load_sweep};
use crate::app::datasets::{coefficients_of, dataset};
use crate::app::effort::{evaluate, parse_method, parse_sharing, parse_without, EffortInput};
use crate::app::fe_effort::{evaluate_fe, wait_for_fe_model};
use crate::app::jobs::{
    solve_now, Direction, GeometryChoice, JobLimits, ModelOverrides, SolveRequest,
};
use crate::app::limits::{limits as limits_of, LimitsInput};
use crate::app::startup::offline_registry;
use crate::app::sweep::{plan_sweep, save_fixture, Solver, SweepCommand};
use crate::app::verify::{render_report, run_verification};
use crate::config::{
    BatchArgs, CapacityArgs, CompareArgs, EffortArgs, FitArgs, HealthcheckArgs, JointArg,
    LimitsArgs, SolveArgs, SolverArg, SweepArgs, VerifyArgs,
};
use crate::dataset::{Method, SegmentsCache};
use crate::model::file::JointModel;

pub use error::{CliError, UsageError};

/// `elbow-effort effort …`: the answer `GET /effort` would give, as a table or as its JSON.
pub fn effort(args: &EffortArgs) -> Result<String, CliError> {
    let registry = offline_registry()?;
    let input = EffortInput {
        muscle: &args.muscle,
        angle_deg: args.angle,
        flexion_deg: args.flexion_deg,
        load_n: args.load,
        mass_kg: args.mass_kg,
        dataset: args.dataset.as_deref(),
        method: parse_method(&args.method)?,
        include_forearm: !args.no_forearm,
        extrapolate: args.extrapolate,
        sharing: parse_sharing(&args.sharing)?,
        without: without_flag(args.without.as_deref())?,
    };
    let request = input.validate()?;
    let answer = if request.query.method == Method::Fe {
        // The FE's answer needs the model condensed: once per call offline (about 3 s).
        let cache = SegmentsCache::new(None, 1);
        wait_for_fe_model(&registry, &cache, request.dataset.as_deref())?;
        evaluate_fe(&registry, &cache, &request)?
    } else {
        evaluate(&registry, &request)?
    };
    if args.json {
        return Ok(serde_json::to_string_pretty(&answer)?);
    }
    Ok(render::effort_table(answer))
}

/// A cache of condensed segments for one offline answer: with `method=fe`, the dataset's model
/// condensed into it first (about 3 s; the command line may wait), else empty.
fn fe_cache_for(
    registry: &crate::dataset::DatasetRegistry,
    method: Method,
    dataset_id: Option<&str>,
) -> Result<SegmentsCache, CliError> {
    let cache = SegmentsCache::new(None, 1);
    if method == Method::Fe {
        wait_for_fe_model(registry, &cache, dataset_id)?;
    }
    Ok(cache)
}

/// `--without`'s muscles (none when absent), by `without=`'s rule.
fn without_flag(text: Option<&str>) -> Result<crate::dataset::MuscleMask, CliError> {
    Ok(text.map(parse_without).transpose()?.unwrap_or_default())
}

/// `elbow-effort batch …`: the answers `POST /effort/batch` gives for the points on stdin (or
/// `--input`), through the same use case (`app::batch::read_batch`): CSV (one row per point ×
/// muscle, the route's `text/csv` answer byte for byte) or the route's JSON. A body starting with
/// `{` is the route's JSON body, anything else CSV with a header row.
pub fn batch(args: &BatchArgs) -> Result<String, CliError> {
    let text = match &args.input {
        Some(path) => std::fs::read(path).map_err(|source| CliError::Read {
            path: path.display().to_string(),
            source,
        })?,
        None => {
            let mut bytes = Vec::new();
            std::io::stdin()
                .read_to_end(&mut bytes)
                .map_err(|source| CliError::Read {
                    path: "stdin".into(),
                    source,
                })?;
            bytes
        }
    };
    let flags = SettingsGiven {
        dataset: args.dataset.clone(),
        method: args.method.as_deref().map(parse_method).transpose()?,
        include_forearm: args.no_forearm.then_some(false),
        extrapolate: args.extrapolate.then_some(true),
        sharing: args.sharing.as_deref().map(parse_sharing).transpose()?,
        without: args.without.as_deref().map(parse_without).transpose()?,
    };
    let body = if text.trim_ascii_start().starts_with(b"{") {
        BatchInput::Json(&text)
    } else {
        BatchInput::Csv(&text)
    };
    let registry = offline_registry()?;
    let cache = SegmentsCache::new(None, 1);
    if flags.method == Some(Method::Fe) {
        wait_for_fe_model(&registry, &cache, flags.dataset.as_deref())?;
    }
    let batch = read_batch(&registry, flags, body)?.with_fe_cache(&cache)?;
    if args.json {
        return Ok(render::batch_json(batch.answers())?);
    }
    let mut out = csv_answer(batch).text;
    // `main` ends what it prints with a line end of its own.
    out.pop();
    Ok(out)
}

/// `elbow-effort limits …`: the answer `GET /limits` would give, as a table or as its JSON.
pub fn limits(args: &LimitsArgs) -> Result<String, CliError> {
    let registry = offline_registry()?;
    let input = LimitsInput {
        muscle: &args.muscle,
        load_n: args.load,
        mass_kg: args.mass_kg,
        max_effort_n: args.max_effort,
        max_utilization: args.max_utilization,
        dataset: args.dataset.as_deref(),
        method: parse_method(&args.method)?,
        include_forearm: !args.no_forearm,
        extrapolate: args.extrapolate,
        sharing: parse_sharing(&args.sharing)?,
        without: without_flag(args.without.as_deref())?,
    };
    let request = input.validate()?;
    let cache = fe_cache_for(&registry, request.method, request.dataset.as_deref())?;
    let answer = limits_of(&registry, &cache, &request)?;
    if args.json {
        return Ok(serde_json::to_string_pretty(&answer)?);
    }
    Ok(render::limits_table(&answer, input.method))
}

/// `elbow-effort capacity …`: the answer `GET /capacity` would give, as a table or its JSON.
pub fn capacity(args: &CapacityArgs) -> Result<String, CliError> {
    let registry = offline_registry()?;
    let input = CapacityInput {
        muscle: &args.muscle,
        angle_deg: args.angle,
        flexion_deg: args.flexion_deg,
        max_effort_n: args.max_effort,
        max_utilization: args.max_utilization,
        dataset: args.dataset.as_deref(),
        method: parse_method(&args.method)?,
        include_forearm: !args.no_forearm,
        extrapolate: args.extrapolate,
        sharing: parse_sharing(&args.sharing)?,
        without: without_flag(args.without.as_deref())?,
    };
    let request = input.validate()?;
    let cache = fe_cache_for(&registry, request.method, request.dataset.as_deref())?;
    let answer = capacity_of(&registry, &cache, &request)?;
    if args.json {
        return Ok(serde_json::to_string_pretty(&answer)?);
    }
    Ok(render::capacity_table(&answer))
}

/// `elbow-effort fit …`: Table 3's layout — coefficients, their 95% bounds beneath, SSE, R², RMSE.
pub fn fit(args: &FitArgs) -> Result<String, CliError> {
    let registry = offline_registry()?;
    let dataset = dataset(&registry, Some(&args.dataset))?;
    if args.json {
        return Ok(serde_json::to_string_pretty(&coefficients_of(&dataset))?);
    }
    Ok(render::table3_layout(&dataset))
}

/// `elbow-effort sweep`: the FE sweep offline, with a progress bar on a terminal.
pub fn sweep(args: &SweepArgs) -> Result<String, CliError> {
    let command = SweepCommand {
        model: args.model.as_deref(),
        h_mm: args.h,
        angles_deg: args.angles.clone(),
        joint: args.joint.map(|joint| match joint {
            JointArg::Hinge => JointModel::Hinge,
            JointArg::CartilageTies => JointModel::CartilageTies,
        }),
        solver: args.solver.map(|solver| match solver {
            SolverArg::Direct => Solver::Direct,
            SolverArg::Iterative => Solver::Iterative,
        }),
        fields: args.no_fields.then_some(false),
    };
    let plan = plan_sweep(&command)?;
    let bar = progress_bar()?;
    let result = plan.run(&|stage: &str, fraction: f64| show_progress(&bar, stage, fraction))?;
    bar.finish_and_clear();
    if let Some(out) = &args.out {
        save_fixture(out, &result)?;
    }
    if args.json {
        return Ok(serde_json::to_string_pretty(&result)?);
    }
    Ok(render::sweep_table(&result))
}

/// `elbow-effort compare`: our sweep beside the paper's Table 2 — force and length of the five
/// muscles the paper reports at its 13 angles, with the differences — as a Markdown table.
pub fn compare(args: &CompareArgs) -> Result<String, CliError> {
    let sweep = load_sweep(args.sweep.as_deref())?;
    Ok(render::comparison_markdown(&compare_with_paper(sweep)?))
}

/// `elbow-effort solve`: one FE solve in the foreground, as `POST /solve` would run it.
pub fn solve(args: &SolveArgs) -> Result<String, CliError> {
    let direction = match args.direction.as_str() {
        "down" => Direction::Down,
        "up" => Direction::Up,
        "both" => Direction::Both,
        other => return Err(UsageError::Direction(other.to_string()).into()),
    };
    let geometry = match args.geometry.as_str() {
        "linear" => GeometryChoice::Linear,
        "nonlinear" => GeometryChoice::Nonlinear,
        other => return Err(UsageError::Geometry(other.to_string()).into()),
    };
    let model: Option<ModelOverrides> = match &args.model {
        Some(text) => Some(serde_json::from_str(text).map_err(UsageError::ModelOverrides)?),
        None => None,
    };
    let request = SolveRequest {
        angle: args.angle,
        angles: args.angles.clone(),
        load: Some(args.load),
        direction: Some(direction),
        h: args.h,
        model,
        geometry: Some(geometry),
        fields: None,
        solver: None,
    };
    let bar = progress_bar()?;
    let (result, vtu) = solve_now(&request, &JobLimits::default(), &|stage: &str, fraction| {
        show_progress(&bar, stage, fraction)
    })?;
    bar.finish_and_clear();
    if let (Some(path), Some(bytes)) = (&args.vtu, vtu) {
        std::fs::write(path, bytes).map_err(|source| CliError::Write {
            path: path.clone(),
            source,
        })?;
    }
    if args.json {
        return Ok(serde_json::to_string_pretty(&result)?);
    }
    Ok(render::solve_table(&result))
}

/// `elbow-effort verify`: the FE verification cases (the same functions the tests assert on);
/// an error — so a non-zero exit — when any fails, with the report still printed.
pub fn verify(args: &VerifyArgs) -> Result<String, CliError> {
    let report = run_verification();
    let text = if args.json {
        serde_json::to_string_pretty(&report)?
    } else {
        render_report(&report)
    };
    if report.all_passed() {
        Ok(text)
    } else {
        Err(CliError::VerificationFailed { report: text })
    }
}

/// `elbow-effort healthcheck`: Ok when the service answers its health URL with 200.
pub fn healthcheck(args: &HealthcheckArgs) -> Result<String, CliError> {
    let url = args
        .url
        .clone()
        .unwrap_or_else(|| format!("http://127.0.0.1:{}/healthz", args.port));
    healthcheck::probe(&url, Duration::from_secs(args.timeout_secs.max(1)))?;
    Ok(String::new())
}

fn progress_bar() -> Result<indicatif::ProgressBar, CliError> {
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(indicatif::ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:40} {percent:>3}% {msg}",
    )?);
    Ok(bar)
}

fn show_progress(bar: &indicatif::ProgressBar, stage: &str, fraction: f64) -> Result<(), String> {
    bar.set_message(stage.to_string());
    bar.set_position((fraction * 1000.0) as u64);
    Ok(())
}
