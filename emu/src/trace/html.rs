//! The replay page: one self-contained HTML file (inline CSS and JavaScript, the run's
//! [`Replay`] inline as JSON; nothing fetched, no fonts, no network) that plays a run back.
//!
//! The page (`replay.html` beside this file) draws the arenas, obstacles, robots with their
//! heading, trails, sonar beams (an echo as a filled wedge to its range, a time-out as a
//! dashed outline to the time-out range, both clipped to the robot's arena), motor states,
//! and for learning robots the probability tables as heat maps and the fitness curve; with
//! play/pause, a time slider and a speed choice. `#t=SECONDS` in the address opens it at that
//! time.
//!
//! Layout contract (tests rely on it, see `tests/replay_page.rs`): the world canvas is
//! [`WORLD_W_PX`] x [`WORLD_H_PX`] CSS pixels at page position ([`WORLD_LEFT_PX`],
//! [`WORLD_TOP_PX`]); the world's bounds (arenas, obstacles and every recorded position)
//! are fitted inside it with [`WORLD_MARGIN_PX`] on each side, centred, y up. The page records
//! `window.onerror` and `console.error` into `#errors` and marks `<body data-state="rendered">`
//! after its first frame is drawn.

use super::replay::Replay;

/// The page template; `/*REPLAY_JSON*/` is replaced by the data.
const TEMPLATE: &str = include_str!("replay.html");
const PLACEHOLDER: &str = "/*REPLAY_JSON*/";

/// World canvas placement and size on the page (CSS pixels).
pub const WORLD_LEFT_PX: f64 = 0.0;
pub const WORLD_TOP_PX: f64 = 44.0;
pub const WORLD_W_PX: f64 = 760.0;
pub const WORLD_H_PX: f64 = 520.0;
pub const WORLD_MARGIN_PX: f64 = 16.0;

/// The page for `replay`.
pub fn replay_html(replay: &Replay) -> String {
    let json = serde_json::to_string(replay).unwrap_or_else(|_| "null".into());
    // Inside <script>, `</script` or `<!--` would end or bend the element: JSON allows `<`
    // only inside strings, where \u003c means the same.
    let json = json.replace('<', "\\u003c");
    TEMPLATE.replacen(PLACEHOLDER, &json, 1)
}

/// The data inside a page written by [`replay_html`], as JSON text (for tests and tools).
pub fn replay_json(page: &str) -> Option<&str> {
    let start = page.find("id=\"replay-data\">")? + "id=\"replay-data\">".len();
    let len = page[start..].find("</script>")?;
    Some(&page[start..start + len])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_template_has_one_placeholder_and_fetches_nothing() {
        assert_eq!(TEMPLATE.matches(PLACEHOLDER).count(), 1);
        // No network: no URL schemes, no external resources of any kind.
        for banned in ["http:", "https:", "//cdn", "@import", "src=", "href=", "url(", "fetch("] {
            assert!(!TEMPLATE.contains(banned), "the page template contains `{banned}`");
        }
        // The layout numbers the tests compute from are the page's.
        for (name, v) in [
            ("WORLD_LEFT", WORLD_LEFT_PX),
            ("WORLD_TOP", WORLD_TOP_PX),
            ("WORLD_W", WORLD_W_PX),
            ("WORLD_H", WORLD_H_PX),
            ("WORLD_MARGIN", WORLD_MARGIN_PX),
        ] {
            let decl = format!("const {name} = {v};");
            assert!(TEMPLATE.contains(&decl), "the page template lacks `{decl}`");
        }
    }
}
