//! The page for people (`/`, `/explorer`, `/assets/…`) in-process: the form answered without
//! script as `/effort` answers, the plots it embeds served, the explorer listing every
//! operation of the document. The browser drives them in `tests/end_to_end/browser.rs`.

use crate::common;

/// The text of every `<strong class="effort">` of the page: the forces it states.
fn efforts_shown(html: &str) -> Vec<String> {
    html.split("<strong class=\"effort\">")
        .skip(1)
        .map(|rest| rest.split("</strong>").next().unwrap().to_string())
        .collect()
}

/// The `src` of every `<img>`.
fn image_sources(html: &str) -> Vec<String> {
    html.split("<img ")
        .skip(1)
        .filter_map(|rest| rest.split("src=\"").nth(1))
        .map(|rest| rest.split('"').next().unwrap().replace("&amp;", "&"))
        .collect()
}

#[tokio::test]
async fn the_page_loads_with_its_form_plots_and_assets() {
    let app = common::app();
    let page = common::get(&app, "/").await;
    assert_eq!(page.status, 200);
    assert_eq!(page.content_type, "text/html; charset=utf-8");
    let html = page.text();
    assert!(
        html.contains("<form id=\"effort-form\" class=\"ask grid\" method=\"get\" action=\"/\">")
    );
    for field in [
        "muscle",
        "angle",
        "load",
        "dataset",
        "method",
        "include_forearm",
    ] {
        let control = format!("effort-{field}");
        assert!(
            html.contains(&format!("<label for=\"{control}\">")),
            "{field} has a label"
        );
        assert!(
            html.contains(&format!("id=\"{control}\" name=\"{field}\"")),
            "{field}'s control is the one labelled, named as /effort's parameter"
        );
    }
    // The sharing selector offers the three criteria, and `without` the arm26 set.
    for form in ["effort", "limits", "capacity"] {
        assert!(
            html.contains(&format!("id=\"{form}-sharing\" name=\"sharing\"")),
            "{form} offers the sharing"
        );
    }
    for criterion in ["fe", "rigid", "static_optimization"] {
        assert!(
            html.contains(&format!("value=\"{criterion}\"")),
            "{criterion}"
        );
    }
    assert!(
        html.contains("href=\"/explorer\""),
        "the explorer is linked"
    );
    let images = image_sources(&html);
    assert_eq!(images.len(), 2, "{images:?}");
    for src in images {
        let plot = common::get(&app, &src).await;
        assert_eq!(plot.status, 200, "{src}: {}", plot.text());
        assert_eq!(plot.content_type, "image/svg+xml");
    }
    for asset in ["page.css", "page.js", "explorer.js"] {
        let reply = common::get(&app, &format!("/assets/{asset}")).await;
        assert_eq!(reply.status, 200, "{asset}");
        assert!(!reply.body.is_empty());
    }
    assert_eq!(common::get(&app, "/assets/nope.js").await.status, 404);
    // No asset is fetched from elsewhere: every src and href is this server's.
    for attribute in ["src=\"http", "href=\"http", "src=\"//", "href=\"//"] {
        assert!(!html.contains(attribute), "{attribute}");
    }
}

#[tokio::test]
async fn the_form_is_answered_without_script_as_effort_answers() {
    let app = common::app();
    let query = "muscle=flexors&angle=119&load=235&dataset=paper&method=curve&include_forearm=true";
    // As the form sends it (with `op`), and as a hand-typed link without it.
    let page = common::get(&app, &format!("/?op=effort&{query}")).await;
    assert_eq!(page.status, 200);
    let html = page.text();
    let without_op = common::get(&app, &format!("/?{query}")).await.text();
    assert_eq!(efforts_shown(&without_op), efforts_shown(&html));
    let api = common::get(&app, &format!("/effort?{query}")).await.json();
    let expected: Vec<String> = api["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| format!("{:.1} N", e["effort_n"].as_f64().unwrap()))
        .collect();
    assert_eq!(efforts_shown(&html), expected);
    // The curves plot marks this answer.
    let curves = image_sources(&html)
        .into_iter()
        .find(|s| s.starts_with("/plots/curves.svg"))
        .unwrap();
    assert!(curves.contains("angle=119"), "{curves}");
    assert!(curves.contains("muscle=flexors"), "{curves}");
    // The form keeps what was asked, and the answer says how it was obtained.
    assert!(html.contains("<option value=\"flexors\" selected>"));
    assert!(html.contains("From dataset paper, sharing fe, method curve."));
    // The surface shown is of the group's first muscle answered.
    let first = api["results"][0]["muscle"].as_str().unwrap();
    let surface = image_sources(&html)
        .into_iter()
        .find(|s| s.starts_with("/plots/surface.svg"))
        .unwrap();
    assert_eq!(
        surface,
        format!("/plots/surface.svg?muscle={first}&dataset=paper")
    );
}

/// The sharing selector's answer is `/effort`'s with that sharing, and the page says which (the
/// form sends `without=` empty when none is left out, which the route takes as none).
#[tokio::test]
async fn the_sharing_chosen_on_the_form_is_the_one_answered_and_named() {
    let app = common::app();
    for (sharing, without) in [("static_optimization", "brachioradialis"), ("rigid", "")] {
        let query = format!(
            "muscle=flexors&angle=94&load=150&dataset=fe&method=curve&sharing={sharing}&without={without}&include_forearm=true"
        );
        let page = common::get(&app, &format!("/?op=effort&{query}")).await;
        assert_eq!(page.status, 200, "{}", page.text());
        let html = page.text();
        let api = common::get(&app, &format!("/effort?{query}")).await;
        assert_eq!(api.status, 200, "{}", api.text());
        let expected: Vec<String> = api.json()["results"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| format!("{:.1} N", e["effort_n"].as_f64().unwrap()))
            .collect();
        assert_eq!(efforts_shown(&html), expected);
        assert!(
            html.contains(&format!("From dataset fe, sharing {sharing}, computed")),
            "{sharing} named"
        );
        assert!(html.contains(&format!("<option value=\"{sharing}\" selected>")));
        let curves = image_sources(&html)
            .into_iter()
            .find(|s| s.starts_with("/plots/curves.svg"))
            .unwrap();
        assert!(curves.contains(&format!("sharing={sharing}")), "{curves}");
        assert_eq!(
            common::get(&app, &curves.replace("&amp;", "&"))
                .await
                .status,
            200
        );
    }
}

#[tokio::test]
async fn an_unknown_form_is_a_404_naming_the_forms() {
    let app = common::app();
    let page = common::get(&app, "/?op=nope&muscle=all&angle=90&load=10").await;
    assert_eq!(page.status, 404);
    let html = page.text();
    assert!(html.contains("role=\"alert\""));
    assert!(
        html.contains("the page has no form &#39;nope&#39;"),
        "{html}"
    );
    assert!(efforts_shown(&html).is_empty());
}

#[tokio::test]
async fn a_bad_question_is_answered_with_the_problem_in_words() {
    let app = common::app();
    let page = common::get(&app, "/?muscle=long_biceps&angle=20&load=100&dataset=paper").await;
    let api = common::get(
        &app,
        "/effort?muscle=long_biceps&angle=20&load=100&dataset=paper",
    )
    .await;
    assert_eq!(page.status, api.status);
    let detail = api.json()["detail"].as_str().unwrap().to_string();
    let html = page.text();
    assert!(html.contains("role=\"alert\""));
    let shown = detail.replace('\'', "&#39;");
    assert!(html.contains(&shown), "{detail} in the page");
    assert!(efforts_shown(&html).is_empty());
}

#[tokio::test]
async fn the_explorer_lists_every_operation_of_the_document() {
    let app = common::app();
    let page = common::get(&app, "/explorer").await;
    assert_eq!(page.status, 200);
    let html = page.text();
    let spec = serde_json::to_value(elbow_effort::http::openapi()).unwrap();
    let mut count = 0;
    for (path, item) in spec["paths"].as_object().unwrap() {
        for method in item.as_object().unwrap().keys() {
            let heading = format!("<code>{} {}</code></h2>", method.to_uppercase(), path);
            assert!(html.contains(&heading), "{heading}");
            count += 1;
        }
    }
    assert_eq!(html.matches("class=\"operation\"").count(), count);
    assert!(html.contains("id=\"op-get-effort\""));
    // /effort's try-it form starts from the document's examples.
    assert!(html.contains("muscle") && html.contains("angle=119"));
}

/// The text of every `<strong class="{class}">` of the page.
fn strong_shown(html: &str, class: &str) -> Vec<String> {
    html.split(&format!("<strong class=\"{class}\">"))
        .skip(1)
        .map(|rest| rest.split("</strong>").next().unwrap().to_string())
        .collect()
}

/// Intervals as the page prints them, from the API's numbers: each end to 0.1° (no trailing
/// ".0"), joined by ", " and a last " and ".
fn intervals_printed(intervals: &serde_json::Value) -> String {
    let end = |x: f64| format!("{}", (x * 10.0).round() / 10.0);
    let words: Vec<String> = intervals
        .as_array()
        .unwrap()
        .iter()
        .map(|i| {
            let [lo, hi] = [i[0].as_f64().unwrap(), i[1].as_f64().unwrap()];
            format!("{}–{}°", end(lo), end(hi))
        })
        .collect();
    match words.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, init)) => format!("{} and {last}", init.join(", ")),
    }
}

/// The answers of a `/limits` reply, the group's first and then each member's.
fn limits_answers(api: &serde_json::Value) -> Vec<serde_json::Value> {
    let mut all = vec![api.clone()];
    if let Some(members) = api["by_muscle"].as_array() {
        all.extend(members.iter().cloned());
    }
    all
}

#[tokio::test]
async fn the_limits_form_states_the_intervals_limits_answers() {
    let app = common::app();
    for query in [
        "muscle=lateral_triceps&load=150&max_effort=200&dataset=paper&method=curve&include_forearm=true",
        "muscle=flexors&load=235&max_effort=300&dataset=fe&method=surface&include_forearm=false",
    ] {
        let page = common::get(&app, &format!("/?op=limits&{query}")).await;
        assert_eq!(page.status, 200, "{query}");
        let html = page.text();
        let api = common::get(&app, &format!("/limits?{query}")).await;
        assert_eq!(api.status, 200, "{query}");
        let api = api.json();
        let answers = limits_answers(&api);
        let nonempty = |key: &str| -> Vec<String> {
            answers
                .iter()
                .filter(|a| !a[key].as_array().unwrap().is_empty())
                .map(|a| intervals_printed(&a[key]))
                .collect()
        };
        assert_eq!(strong_shown(&html, "within"), nonempty("within_deg"), "{query}");
        assert_eq!(
            strong_shown(&html, "exceeded"),
            nonempty("exceeded_deg"),
            "{query}"
        );
        // The curves plot tints the angles over the limit, for the muscles asked.
        let curves = image_sources(&html)
            .into_iter()
            .find(|s| s.starts_with("/plots/curves.svg"))
            .unwrap();
        let limit = api["limit_n"].as_f64().unwrap();
        assert!(
            curves.contains(&format!("shade_max_effort={limit}")),
            "{curves}"
        );
        assert!(
            curves.contains(&format!("muscle={}", api["muscle"].as_str().unwrap())),
            "{curves}"
        );
        assert_eq!(common::get(&app, &curves).await.status, 200, "{curves}");
    }
}

#[tokio::test]
async fn the_capacity_form_states_the_load_capacity_answers() {
    let app = common::app();
    for query in [
        "muscle=flexors&angle=94&max_utilization=1&dataset=paper&method=curve&include_forearm=true",
        "muscle=long_triceps&angle=60&max_utilization=0.5&dataset=fe&method=surface&include_forearm=true",
    ] {
        let page = common::get(&app, &format!("/?op=capacity&{query}")).await;
        assert_eq!(page.status, 200, "{query}");
        let html = page.text();
        let api = common::get(&app, &format!("/capacity?{query}")).await;
        assert_eq!(api.status, 200, "{query}");
        let api = api.json();
        let answers = limits_answers(&api);
        let printed = |key: &str, decimals: usize, unit: &str| -> Vec<String> {
            answers
                .iter()
                .map(|a| format!("{:.*} {unit}", decimals, a[key].as_f64().unwrap()))
                .collect()
        };
        assert_eq!(
            strong_shown(&html, "capacity"),
            printed("max_load_n", 1, "N"),
            "{query}"
        );
        assert_eq!(
            strong_shown(&html, "capacity-mass"),
            printed("max_mass_kg", 2, "kg"),
            "{query}"
        );
        let limiting: elbow_effort::muscles::Muscle =
            serde_json::from_value(api["limiting_muscle"].clone()).unwrap();
        assert!(
            html.contains(&format!("limited by {}", limiting.display_name())),
            "{query}"
        );
        // The surface shown is the limiting muscle's.
        let surface = image_sources(&html)
            .into_iter()
            .find(|s| s.starts_with("/plots/surface.svg"))
            .unwrap();
        assert!(
            surface.contains(&format!("muscle={}", limiting.id())),
            "{surface}"
        );
    }
}

#[tokio::test]
async fn a_bad_limits_or_capacity_question_gets_the_routes_problem_in_words() {
    let app = common::app();
    for (op, query) in [
        // Both limits: 400.
        (
            "limits",
            "muscle=lateral_triceps&load=150&max_effort=200&max_utilization=0.5",
        ),
        // No load: 400.
        ("limits", "muscle=flexors&max_effort=200"),
        // A limit out of range: 422.
        ("limits", "muscle=flexors&load=100&max_effort=-3"),
        // An angle outside the dataset's range: 422.
        ("capacity", "muscle=flexors&angle=20&dataset=paper"),
        // An unknown muscle: 404.
        ("capacity", "muscle=nope&angle=90"),
    ] {
        let page = common::get(&app, &format!("/?op={op}&{query}")).await;
        let api = common::get(&app, &format!("/{op}?{query}")).await;
        assert!(api.status.is_client_error(), "{op}?{query}: {}", api.status);
        assert_eq!(page.status, api.status, "{op}?{query}");
        let detail = api.json()["detail"].as_str().unwrap().to_string();
        let html = page.text();
        assert!(html.contains("role=\"alert\""));
        let shown = detail.replace('\'', "&#39;");
        assert!(html.contains(&shown), "{detail} in the page");
        assert!(strong_shown(&html, "capacity").is_empty());
        assert!(strong_shown(&html, "within").is_empty());
    }
}
