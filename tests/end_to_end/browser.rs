//! The page in a real browser: headless Chromium, driven through chromedriver's WebDriver API
//! (plain HTTP, with reqwest), against a real `elbow-effort serve`. The form is filled and
//! submitted as a person would, the answer shown is checked against the API's, the screenshot
//! is checked not blank, a solve job runs from the jobs panel and its forces table is checked
//! against its result, and the explorer shows `/effort` and sends it.
//!
//! Chromium and chromedriver (Debian's `chromium`, `chromium-driver`; `.ci/run` installs them)
//! must be installed: without them the test fails rather than passing unrun. With
//! `ELBOW_EFFORT_SCREENSHOT_DIR` set, the screenshots are also written there (how
//! `docs/page*.png` are made).

use std::io::Cursor;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine as _;
use serde_json::{json, Value};

use crate::common::server::Server;

const SCREENSHOT_DIR: &str = "ELBOW_EFFORT_SCREENSHOT_DIR";
/// WebDriver's key of an element reference in its answers.
const ELEMENT: &str = "element-6066-11e4-a52e-4f735466cecf";

/// The first of `names` that is an executable file on PATH (or an absolute path that exists).
fn program(names: &[&str]) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    names.iter().find_map(|name| {
        let direct = PathBuf::from(name);
        if direct.is_absolute() {
            return direct.is_file().then_some(direct);
        }
        std::env::split_paths(&path)
            .map(|dir| dir.join(name))
            .find(|p| p.is_file())
    })
}

/// chromedriver with one Chromium session; the chromedriver process leads its own process
/// group, so dropping the driver ends the browser it started too.
struct Driver {
    child: Child,
    base: String,
    session: String,
    client: reqwest::Client,
}

impl Driver {
    async fn start(chromedriver: &Path, chromium: &Path, profile: &Path) -> Self {
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let child = {
            use std::os::unix::process::CommandExt as _;
            Command::new(chromedriver)
                .arg(format!("--port={port}"))
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .process_group(0)
                .spawn()
                .expect("chromedriver starts")
        };
        let base = format!("http://127.0.0.1:{port}");
        // A browser that stops answering fails the test instead of hanging it: no single
        // command here (a page load of this server included) takes a minute.
        let client = reqwest::Client::builder()
            .timeout(Duration::from_secs(60))
            .build()
            .expect("an HTTP client");
        let deadline = Instant::now() + Duration::from_secs(30);
        loop {
            let ready = client.get(format!("{base}/status")).send().await;
            if let Ok(r) = ready {
                let status: Value = r.json().await.unwrap_or_default();
                if status["value"]["ready"] == true {
                    break;
                }
            }
            assert!(Instant::now() < deadline, "chromedriver never became ready");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
        let args = [
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--window-size=1280,1000",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([format!("--user-data-dir={}", profile.display())])
        .collect::<Vec<_>>();
        let capabilities = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": chromium, "args": args},
        }}});
        let mut driver = Self {
            child,
            base,
            session: String::new(),
            client,
        };
        let session = driver.send("POST", "/session", Some(capabilities)).await;
        driver.session = session["sessionId"]
            .as_str()
            .expect("a session id")
            .to_string();
        driver
    }

    /// One WebDriver command; its `value`. A WebDriver error fails the test with its message.
    async fn send(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let url = if path == "/session" {
            format!("{}{path}", self.base)
        } else {
            format!("{}/session/{}{path}", self.base, self.session)
        };
        let request = match method {
            "GET" => self.client.get(url),
            "DELETE" => self.client.delete(url),
            _ => self.client.post(url).json(&body.unwrap_or(json!({}))),
        };
        let reply: Value = request
            .send()
            .await
            .expect("chromedriver answers")
            .json()
            .await
            .expect("chromedriver answers JSON");
        let value = reply["value"].clone();
        if let Some(error) = value.get("error").filter(|e| !e.is_null()) {
            panic!("WebDriver {method} {path}: {error}: {}", value["message"]);
        }
        value
    }

    async fn goto(&self, url: &str) {
        self.send("POST", "/url", Some(json!({ "url": url }))).await;
    }

    async fn elements(&self, css: &str) -> Vec<String> {
        let found = self
            .send(
                "POST",
                "/elements",
                Some(json!({"using": "css selector", "value": css})),
            )
            .await;
        found
            .as_array()
            .into_iter()
            .flatten()
            .map(|e| e[ELEMENT].as_str().unwrap().to_string())
            .collect()
    }

    /// The elements matching `css`, waiting up to `timeout` for one to exist.
    async fn wait_for(&self, css: &str, timeout: Duration) -> Vec<String> {
        let deadline = Instant::now() + timeout;
        loop {
            let found = self.elements(css).await;
            if !found.is_empty() {
                return found;
            }
            assert!(Instant::now() < deadline, "no element {css} appeared");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    }

    async fn text(&self, element: &str) -> String {
        let text = self
            .send("GET", &format!("/element/{element}/text"), None)
            .await;
        text.as_str().unwrap_or("").to_string()
    }

    async fn click(&self, css: &str) {
        let element = &self.wait_for(css, Duration::from_secs(10)).await[0];
        self.send("POST", &format!("/element/{element}/click"), None)
            .await;
    }

    /// Clears the field and types `text` into it, as a person would.
    async fn type_into(&self, css: &str, text: &str) {
        let element = &self.wait_for(css, Duration::from_secs(10)).await[0];
        self.send("POST", &format!("/element/{element}/clear"), None)
            .await;
        self.send(
            "POST",
            &format!("/element/{element}/value"),
            Some(json!({ "text": text })),
        )
        .await;
    }

    async fn script(&self, script: &str) -> Value {
        self.send(
            "POST",
            "/execute/sync",
            Some(json!({"script": script, "args": []})),
        )
        .await
    }

    /// Waits until `script` returns true.
    async fn wait_until(&self, script: &str, timeout: Duration) {
        let deadline = Instant::now() + timeout;
        while self.script(script).await != Value::Bool(true) {
            assert!(Instant::now() < deadline, "never true: {script}");
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    }

    async fn resize(&self, width: u32, height: u32) {
        self.send(
            "POST",
            "/window/rect",
            Some(json!({"width": width, "height": height})),
        )
        .await;
    }

    /// The viewport as PNG bytes.
    async fn screenshot(&self) -> Vec<u8> {
        let encoded = self.send("GET", "/screenshot", None).await;
        base64::engine::general_purpose::STANDARD
            .decode(encoded.as_str().expect("a base64 PNG"))
            .expect("valid base64")
    }

    async fn quit(mut self) {
        let _ = self
            .client
            .delete(format!("{}/session/{}", self.base, self.session))
            .send()
            .await;
        self.session.clear();
    }
}

impl Drop for Driver {
    fn drop(&mut self) {
        // The whole group: chromedriver and the browser it started.
        let _ = Command::new("kill")
            .args(["-KILL", "--", &format!("-{}", self.child.id())])
            .status();
        let _ = self.child.wait();
    }
}

/// The number of distinct colours of a PNG: 1 for a blank page.
fn distinct_colours(png_bytes: &[u8]) -> usize {
    let decoder = png::Decoder::new(Cursor::new(png_bytes));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut pixels = vec![0; reader.output_buffer_size()];
    let frame = reader.next_frame(&mut pixels).expect("a PNG frame");
    let channels = frame.color_type.samples();
    let colours: std::collections::BTreeSet<&[u8]> =
        pixels[..frame.buffer_size()].chunks(channels).collect();
    colours.len()
}

fn keep_screenshot(name: &str, png: &[u8]) {
    if let Some(dir) = std::env::var_os(SCREENSHOT_DIR) {
        std::fs::write(Path::new(&dir).join(name), png).expect("the screenshot is written");
    }
}

#[tokio::test]
async fn the_page_works_in_a_real_browser() {
    let chromedriver = program(&["chromedriver"]);
    let chromium = program(&["/usr/lib/chromium/chromium", "chromium", "chromium-browser"]);
    // A missing browser fails the test: it never passes without having run.
    let (Some(chromedriver), Some(chromium)) = (chromedriver, chromium) else {
        panic!(
            "the page's browser test needs chromium and chromedriver \
(Debian: apt-get install chromium chromium-driver, as .ci/run does)"
        );
    };
    let data_dir = tempfile::tempdir().unwrap();
    let profile = tempfile::tempdir().unwrap();
    let server = Server::start(data_dir.path(), &["--workers", "1"]);
    let client = reqwest::Client::new();
    server.ready(&client).await;
    let driver = Driver::start(&chromedriver, &chromium, profile.path()).await;

    eprintln!("browser: the form");
    // Fill and submit the form.
    driver.goto(&server.url("/")).await;
    driver
        .wait_for("#effort-form", Duration::from_secs(30))
        .await;
    driver.click("#effort-muscle option[value='flexors']").await;
    driver.type_into("#effort-angle", "119").await;
    driver.type_into("#effort-load", "235").await;
    driver.click("#effort-dataset option[value='paper']").await;
    driver.click("#effort-form button[type='submit']").await;
    let shown = driver
        .wait_for("strong.effort", Duration::from_secs(30))
        .await;
    let mut shown_text = Vec::new();
    for element in &shown {
        shown_text.push(driver.text(element).await);
    }
    let api: Value = client
        .get(server.url(
            "/effort?muscle=flexors&angle=119&load=235&dataset=paper&method=curve&include_forearm=true",
        ))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let expected: Vec<String> = api["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| format!("{:.1} N", e["effort_n"].as_f64().unwrap()))
        .collect();
    assert_eq!(shown_text, expected, "the answer shown is the API's");

    eprintln!("browser: the plots");
    // The plots load, and the picture is not blank.
    driver
        .wait_until(
            "return Array.from(document.images).every(i => i.complete && i.naturalWidth > 0)",
            Duration::from_secs(30),
        )
        .await;
    let png = driver.screenshot().await;
    let colours = distinct_colours(&png);
    assert!(colours > 50, "the screenshot has {colours} colours: blank?");

    eprintln!("browser: the jobs panel");
    // The jobs panel: one solve on a coarse mesh (h = 8 mm, as the jobs tests use, so it is
    // quick), followed to its forces table.
    driver.type_into("#job-h", "8").await;
    driver.click("#job-form button[type='submit']").await;
    driver
        .wait_for("#job-result table", Duration::from_secs(300))
        .await;
    let status = driver.text(&driver.elements("#job-status").await[0]).await;
    let id = status
        .strip_prefix("Job ")
        .and_then(|s| s.split_whitespace().next())
        .unwrap_or_else(|| panic!("a job id in {status:?}"))
        .to_string();
    let result: Value = server
        .get_json(&client, &format!("/jobs/{id}/result"))
        .await;
    let cells = driver.elements("#job-result td").await;
    let rows = result["rows"].as_array().unwrap();
    assert_eq!(cells.len(), 4 * rows.len());
    for (row, chunk) in rows.iter().zip(cells.chunks(4)) {
        assert_eq!(
            driver.text(&chunk[0]).await,
            row["muscle"].as_str().unwrap()
        );
        let force = format!("{:.1}", row["force_n"].as_f64().unwrap());
        assert_eq!(driver.text(&chunk[3]).await, force);
    }
    let vtu_links = driver
        .elements(&format!("#job-result a[href='/jobs/{id}/result.vtu']"))
        .await;
    assert_eq!(vtu_links.len(), 1, "the .vtu download is offered");

    if std::env::var_os(SCREENSHOT_DIR).is_some() {
        // For the README: the answered page down to its curves plot, then a narrow window.
        driver.resize(1280, 1500).await;
        driver
            .goto(&server.url("/?muscle=flexors&angle=119&load=235&dataset=fe"))
            .await;
        driver
            .wait_until(
                "return Array.from(document.images).every(i => i.complete && i.naturalWidth > 0)",
                Duration::from_secs(30),
            )
            .await;
        keep_screenshot("page.png", &driver.screenshot().await);
        driver.resize(420, 1400).await;
        driver
            .goto(&server.url("/?muscle=long_biceps&angle=119&load=235&dataset=paper"))
            .await;
        driver
            .wait_until(
                "return Array.from(document.images).every(i => i.complete && i.naturalWidth > 0)",
                Duration::from_secs(30),
            )
            .await;
        keep_screenshot("page-narrow.png", &driver.screenshot().await);
        driver.resize(1280, 1000).await;
    }

    eprintln!("browser: the explorer");
    // The explorer shows /effort and sends it.
    driver.goto(&server.url("/explorer")).await;
    let operation = driver
        .wait_for("#op-get-effort", Duration::from_secs(30))
        .await;
    let heading = driver.text(&operation[0]).await;
    assert!(heading.contains("GET /effort"), "{heading}");
    driver
        .type_into(
            "#op-get-effort-query",
            "muscle=long_biceps&angle=119&load=235&dataset=paper",
        )
        .await;
    driver.click("#op-get-effort form button").await;
    driver
        .wait_until(
            "return document.querySelector('#op-get-effort pre.response').textContent.startsWith('200')",
            Duration::from_secs(30),
        )
        .await;
    let response = driver
        .text(&driver.elements("#op-get-effort pre.response").await[0])
        .await;
    let single: Value = server
        .get_json(
            &client,
            "/effort?muscle=long_biceps&angle=119&load=235&dataset=paper",
        )
        .await;
    let effort = single["effort_n"].to_string();
    assert!(response.contains(&effort), "{effort} in {response}");
    driver.quit().await;
}
