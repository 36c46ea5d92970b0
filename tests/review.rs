//! The review page, loaded in headless Chromium the way a reviewer opens it: offline, from a
//! file. The page's own script reports whether every image decoded and the video's metadata
//! loaded; the screenshot must show a page, not a blank.

use std::path::Path;
use std::process::Command;

fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

fn chromium_args(profile: &Path) -> Vec<String> {
    [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--autoplay-policy=no-user-gesture-required",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([format!("--user-data-dir={}", profile.display())])
    .collect()
}

#[test]
fn review_page_loads_offline_with_its_video_images_and_events() {
    let browser = chromium();
    if browser.is_none() && std::env::var_os("BOOMSIM_REQUIRE_CHROMIUM").is_some() {
        panic!("chromium is required (BOOMSIM_REQUIRE_CHROMIUM is set) but was not found");
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("liftoff");
    let status = Command::new(env!("CARGO_BIN_EXE_boomsim"))
        .args([
            "review",
            "liftoff",
            "--cpu",
            "--check-step-deg",
            "15",
            "--check-ext-step-m",
            "1",
        ])
        .args([
            "--set",
            "render.width_px=320",
            "--set",
            "render.height_px=180",
        ])
        .args(["--set", "render.fps=4", "--set", "render.msaa=1", "--out"])
        .arg(&out)
        .status()
        .expect("run boomsim review");
    assert!(status.success());
    let page = out.join("review.html");
    let text = std::fs::read_to_string(&page).unwrap();
    assert!(text.contains("lift off"), "the lift-off event is listed");
    assert!(text.contains("onclick=\"jump("), "events jump the video");
    assert!(
        !text.contains("src=\"http"),
        "nothing is fetched from outside"
    );
    // The page's events (built from the render's records in memory) are the ones the render
    // wrote to events.json, each with the thumbnail of its frame.
    let events: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("events.json")).unwrap()).unwrap();
    let events = events["events"].as_array().unwrap();
    assert!(!events.is_empty());
    assert!(text.contains(&format!("<h2>Events ({})</h2>", events.len())));
    for e in events {
        let frame = e["frame"].as_u64().unwrap();
        assert!(
            text.contains(&format!("<img class=\"thumb\" alt=\"frame {frame}\"")),
            "no thumbnail of frame {frame}"
        );
        let kind = e["kind"].as_str().unwrap().replace('_', " ");
        assert!(
            text.contains(&format!("<td class=\"kind\">{kind}")),
            "{kind}"
        );
    }

    let Some(browser) = browser else {
        eprintln!(
            "SKIPPED the browser part: no chromium on PATH (install the Debian package `chromium`)"
        );
        return;
    };

    let url = format!("file://{}", page.display());
    let profile = dir.path().join("profile");
    let dom = Command::new(browser)
        .args(chromium_args(&profile))
        .args(["--virtual-time-budget=20000", "--dump-dom", &url])
        .output()
        .expect("run chromium");
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("data-media=\"ok\""),
        "media did not all load: {}",
        &dom[..dom.len().min(400)]
    );

    let shot = dir.path().join("shot.png");
    let ok = Command::new(browser)
        .args(chromium_args(&profile))
        .args(["--window-size=1280,1600", "--virtual-time-budget=10000"])
        .arg(format!("--screenshot={}", shot.display()))
        .arg(&url)
        .output()
        .expect("run chromium");
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let img = image::open(&shot).expect("screenshot").to_rgb8();
    let mut colours = std::collections::HashSet::new();
    for p in img.pixels().step_by(7) {
        colours.insert(p.0);
    }
    assert!(
        colours.len() > 200,
        "the screenshot looks blank ({} colours)",
        colours.len()
    );
}
