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
    // No sharing selector: the service has no `sharing` parameter.
    assert!(!html.contains("name=\"sharing\""));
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
    assert!(html.contains("From dataset paper, method curve."));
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
