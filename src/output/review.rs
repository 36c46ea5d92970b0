//! The review page: one self-contained HTML file a safety reviewer opens in a browser, offline.
//!
//! Everything it shows is embedded (images and, below a size limit, the video as `data:` URIs;
//! inline CSS and a few lines of inline script; no external scripts or fonts). The event list
//! has a thumbnail of each event's frame; clicking one jumps the video to that time. When all
//! images have decoded and the video's metadata has loaded, the script sets
//! `data-media="ok"` on `<body>` (or names what failed), which the headless-browser test reads.

use base64::Engine;

/// The video, embedded or referenced beside the page.
#[derive(Debug, Clone, PartialEq)]
pub enum VideoRef {
    Embedded(Vec<u8>),
    /// A path relative to the page (a video too large to embed).
    Beside(String),
    None,
}

/// One event row. An event after a rollover is hypothetical (what the static model says had
/// the truck not tipped); its message then starts with [`crate::events::HYPOTHETICAL_PREFIX`],
/// as the render's `events.json` writes it, and the page marks the row.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRow {
    pub time_s: f64,
    pub frame: usize,
    pub kind: String,
    pub hazard: bool,
    pub message: String,
    /// PNG bytes of the event frame's thumbnail.
    pub thumbnail_png: Option<Vec<u8>>,
}

impl EventRow {
    /// Whether the event comes after a rollover (see [`crate::events::Event::hypothetical`]).
    pub fn is_hypothetical(&self) -> bool {
        self.message.starts_with(crate::events::HYPOTHETICAL_PREFIX)
    }
}

/// One stability-check case.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckRow {
    pub name: String,
    pub passed: bool,
    pub worst: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Review {
    pub title: String,
    pub subtitle: String,
    pub video: VideoRef,
    pub events: Vec<EventRow>,
    /// (caption, PNG bytes)
    pub figures: Vec<(String, Vec<u8>)>,
    pub check: Vec<CheckRow>,
    pub check_note: String,
    pub scenario_toml: String,
    /// (label, value) lines about the run: adapter, version, timings.
    pub facts: Vec<(String, String)>,
}

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

fn data_uri(mime: &str, bytes: &[u8]) -> String {
    format!(
        "data:{mime};base64,{}",
        base64::engine::general_purpose::STANDARD.encode(bytes)
    )
}

const STYLE: &str = r#"
body { font-family: "DejaVu Sans", Verdana, sans-serif; margin: 0; background: #f4f4f1; color: #222; }
header { background: #2f3437; color: #fff; padding: 14px 24px; }
header h1 { margin: 0; font-size: 22px; }
header p { margin: 4px 0 0; color: #cfd3d6; }
main { padding: 16px 24px; display: grid; grid-template-columns: minmax(0, 3fr) minmax(0, 2fr); gap: 18px; }
section { background: #fff; border-radius: 6px; padding: 12px 16px; box-shadow: 0 1px 3px rgba(0,0,0,.12); }
section.wide { grid-column: 1 / -1; }
h2 { font-size: 16px; margin: 0 0 10px; }
video { width: 100%; background: #000; border-radius: 4px; }
table { border-collapse: collapse; width: 100%; font-size: 13px; }
td, th { text-align: left; padding: 4px 6px; border-bottom: 1px solid #e3e3e0; vertical-align: middle; }
tr.event { cursor: pointer; }
tr.event:hover { background: #eef4fb; }
tr.hazard td.kind { color: #b3261e; font-weight: bold; }
tr.hypothetical td { color: #777; font-style: italic; }
tr.hypothetical td.kind { color: #777; font-weight: normal; }
p.hypothetical { background: #eee; border-left: 4px solid #888; padding: 6px 10px; }
img.thumb { width: 160px; border-radius: 3px; display: block; }
.pass { color: #1b7a32; font-weight: bold; }
.fail { color: #b3261e; font-weight: bold; }
figure { margin: 0 0 12px; }
figure img { width: 100%; }
figcaption { font-size: 12px; color: #555; }
pre { font-size: 11px; max-height: 420px; overflow: auto; background: #f7f7f5; padding: 8px; }
.verdict { font-size: 18px; margin: 0 0 8px; }
"#;

const SCRIPT: &str = r#"
function jump(t) { const v = document.getElementById('video'); if (v) { v.currentTime = t; v.play().catch(() => {}); } }
window.addEventListener('load', function () {
  const imgs = Array.from(document.images);
  const broken = imgs.filter(i => !(i.complete && i.naturalWidth > 0)).length;
  const v = document.getElementById('video');
  const report = (video) => document.body.setAttribute('data-media',
    (broken === 0 && (video === 'ok' || video === 'none')) ? 'ok' : ('images-broken:' + broken + ' video:' + video));
  if (!v) { report('none'); return; }
  if (v.readyState >= 1) { report('ok'); return; }
  v.addEventListener('loadedmetadata', () => report('ok'));
  v.addEventListener('error', () => report('error'));
});
"#;

/// The whole page.
pub fn html(r: &Review) -> String {
    let mut h = String::with_capacity(1 << 20);
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">");
    h.push_str(&format!("<title>{}</title>", escape(&r.title)));
    h.push_str(&format!(
        "<style>{STYLE}</style><script>{SCRIPT}</script></head>\n<body data-media=\"pending\">"
    ));
    h.push_str(&format!(
        "<header><h1>{}</h1><p>{}</p></header>\n<main>",
        escape(&r.title),
        escape(&r.subtitle)
    ));
    // Video.
    h.push_str("<section><h2>Animation</h2>");
    match &r.video {
        VideoRef::Embedded(bytes) => h.push_str(&format!(
            "<video id=\"video\" controls preload=\"metadata\" src=\"{}\"></video>",
            data_uri("video/mp4", bytes)
        )),
        VideoRef::Beside(path) => h.push_str(&format!(
            "<video id=\"video\" controls preload=\"metadata\" src=\"{}\"></video>",
            escape(path)
        )),
        VideoRef::None => h.push_str("<p>No video was rendered.</p>"),
    }
    h.push_str("</section>\n");
    // Verdict.
    h.push_str("<section><h2>Stability-standard check</h2>");
    if r.check.is_empty() {
        h.push_str("<p>Not run.</p>");
    } else {
        let all = r.check.iter().all(|c| c.passed);
        h.push_str(&format!(
            "<p class=\"verdict\">Verdict: <span class=\"{}\">{}</span></p><table><tr><th>case</th><th>result</th><th>worst pose</th></tr>",
            if all { "pass" } else { "fail" },
            if all { "PASS" } else { "FAIL" }
        ));
        for c in &r.check {
            h.push_str(&format!(
                "<tr><td>{}</td><td class=\"{}\">{}</td><td>{}</td></tr>",
                escape(&c.name),
                if c.passed { "pass" } else { "fail" },
                if c.passed { "PASS" } else { "FAIL" },
                escape(&c.worst)
            ));
        }
        h.push_str("</table>");
    }
    h.push_str(&format!("<p>{}</p>", escape(&r.check_note)));
    if !r.facts.is_empty() {
        h.push_str("<table>");
        for (k, v) in &r.facts {
            h.push_str(&format!(
                "<tr><th>{}</th><td>{}</td></tr>",
                escape(k),
                escape(v)
            ));
        }
        h.push_str("</table>");
    }
    h.push_str("</section>\n");
    // Events.
    h.push_str(&format!(
        "<section class=\"wide\"><h2>Events ({})</h2>",
        r.events.len()
    ));
    if r.events.is_empty() {
        h.push_str(
            "<p>No events: no lift-off, no low margin, no rollover, no loss of mobility.</p>",
        );
    } else {
        if r.events.iter().any(EventRow::is_hypothetical) {
            let at = r
                .events
                .iter()
                .find(|e| e.kind == "rollover" && !e.is_hypothetical())
                .map(|e| format!("at frame {} ({:.2} s)", e.frame, e.time_s))
                .unwrap_or_else(|| "before the first event".into());
            h.push_str(&format!(
                "<p class=\"hypothetical\">The truck rolls over {at}. The static model goes on as if it still stood on its wheels: the events after the rollover (in grey, marked <em>hypothetical</em>) are what would have happened had it not tipped, not what happens to a truck on its side.</p>"
            ));
        }
        h.push_str("<table><tr><th>frame</th><th>time</th><th>event</th><th>what happened</th><th>thumbnail (click a row to jump)</th></tr>");
        for e in &r.events {
            let thumb = e
                .thumbnail_png
                .as_ref()
                .map(|b| {
                    format!(
                        "<img class=\"thumb\" alt=\"frame {}\" src=\"{}\">",
                        e.frame,
                        data_uri("image/png", b)
                    )
                })
                .unwrap_or_default();
            let hypothetical = e.is_hypothetical();
            let kind = if hypothetical {
                format!("{} (hypothetical)", e.kind)
            } else {
                e.kind.clone()
            };
            h.push_str(&format!(
                "<tr class=\"event{}{}\" onclick=\"jump({:.3})\"><td>{}</td><td>{:.2} s</td><td class=\"kind\">{}</td><td>{}</td><td>{}</td></tr>",
                if e.hazard { " hazard" } else { "" },
                if hypothetical { " hypothetical" } else { "" },
                e.time_s,
                e.frame,
                e.time_s,
                escape(&kind),
                escape(&e.message),
                thumb
            ));
        }
        h.push_str("</table>");
    }
    h.push_str("</section>\n");
    // Figures.
    h.push_str("<section class=\"wide\"><h2>Figures</h2>");
    for (caption, png) in &r.figures {
        h.push_str(&format!(
            "<figure><img alt=\"{}\" src=\"{}\"><figcaption>{}</figcaption></figure>",
            escape(caption),
            data_uri("image/png", png),
            escape(caption)
        ));
    }
    h.push_str("</section>\n");
    // Scenario.
    h.push_str(&format!(
        "<section class=\"wide\"><h2>Scenario as resolved</h2><pre>{}</pre></section>\n",
        escape(&r.scenario_toml)
    ));
    h.push_str("</main></body></html>\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    fn review() -> Review {
        Review {
            title: "t <1>".into(),
            subtitle: "s".into(),
            video: VideoRef::Beside("video.mp4".into()),
            events: vec![EventRow {
                time_s: 1.25,
                frame: 5,
                kind: "rollover".into(),
                hazard: true,
                message: "ROLLOVER over the \"left\" edge".into(),
                thumbnail_png: Some(vec![1, 2, 3]),
            }],
            figures: vec![("loads".into(), vec![9, 9])],
            check: vec![CheckRow {
                name: "level".into(),
                passed: false,
                worst: "theta1 90".into(),
            }],
            check_note: String::new(),
            scenario_toml: "name = \"x\" # <b>".into(),
            facts: vec![],
        }
    }

    #[test]
    fn events_after_a_rollover_are_marked_hypothetical() {
        let mut r = review();
        assert!(!html(&r).contains("<p class=\"hypothetical\">"));
        r.events.push(EventRow {
            time_s: 2.0,
            frame: 8,
            kind: "rollover ended".into(),
            hazard: false,
            message: format!(
                "{}weight point back inside the support polygon",
                crate::events::HYPOTHETICAL_PREFIX
            ),
            thumbnail_png: None,
        });
        let h = html(&r);
        assert!(h.contains("<tr class=\"event hypothetical\""), "{h}");
        assert!(h.contains("rollover ended (hypothetical)"));
        assert!(h.contains("<p class=\"hypothetical\">The truck rolls over at frame 5 (1.25 s)"));
        // The rollover row itself is real.
        assert!(h.contains("<tr class=\"event hazard\""));
    }

    #[test]
    fn page_escapes_text_and_embeds_images() {
        let h = html(&review());
        assert!(h.contains("t &lt;1&gt;"));
        assert!(h.contains("&lt;b&gt;"), "scenario text is escaped");
        assert!(h.contains("onclick=\"jump(1.250)\""));
        assert!(
            h.contains("data:image/png;base64,AQID"),
            "thumbnail embedded"
        );
        assert!(h.contains("class=\"fail\">FAIL"));
        assert!(
            !h.contains("http://") && !h.contains("https://"),
            "nothing external"
        );
    }
}
