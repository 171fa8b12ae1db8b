//! `robo80 run --html`: the replay page end to end. The command's file rules (no overwriting
//! without --force, clear errors for bad paths, checked before the run), a page that is a pure
//! function of the run and fetches nothing, and the page in headless Chromium (Debian's
//! `chromium`): it loads without console errors, reaches its rendered state, and a screenshot
//! shows the arena walls and the robots where the scenario's geometry and a plain run of the
//! simulation put them.
//!
//! Without `chromium` on PATH the browser test prints a notice and passes, unless
//! ROBO80_REQUIRE_DATA=1 (as in .ci/run), where it fails.

use robo80_emu::scenario::Scenario;
use robo80_emu::sim::{Sim, SimOptions};
use robo80_emu::trace::html::{
    WORLD_H_PX, WORLD_LEFT_PX, WORLD_MARGIN_PX, WORLD_TOP_PX, WORLD_W_PX,
};
use robo80_emu::world::ArenaShape;
use robo80_emu::Tstates;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn robo80(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_robo80")).args(args).output().unwrap()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("robo80-replay-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `robo80 run` of the paper's set-up for `seconds`, writing the page to `page`.
fn run_html(dir: &Path, seconds: &str, page: &Path) -> Output {
    let out = dir.join(format!("results-{}", page.file_stem().unwrap().to_string_lossy()));
    robo80(&["run", "--seconds", seconds, "--quiet", "--out", s(&out), "--html", s(page)])
}

#[test]
fn html_paths_follow_the_cli_rules_and_the_page_is_a_pure_function_of_the_run() {
    let dir = temp("rules");
    let page = dir.join("a.html");
    let first = run_html(&dir, "2", &page);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    assert!(String::from_utf8_lossy(&first.stdout).contains("21 frames at 10 Hz"));
    let bytes = std::fs::read(&page).unwrap();
    // Again into another file: the same bytes (no time stamps, no host data).
    let other = dir.join("b.html");
    assert!(run_html(&dir, "2", &other).status.success());
    assert_eq!(std::fs::read(&other).unwrap(), bytes, "two runs gave different pages");
    let text = String::from_utf8(bytes.clone()).unwrap();
    // Nothing the page could fetch: no URLs, no external scripts, styles or fonts.
    for banned in ["http:", "https:", "src=", "href=", "url(", "@import", "@font-face"] {
        assert!(!text.contains(banned), "the page contains `{banned}`");
    }
    assert!(!text.contains(s(&dir)), "the page names a host path");
    // An existing file is not overwritten without --force, and the refusal comes first.
    let refused = run_html(&dir, "2", &page);
    assert_eq!(refused.status.code(), Some(1));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(err.contains("--html") && err.contains("exists") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read(&page).unwrap(), bytes);
    // A folder, or a file in a folder that does not exist: clear errors.
    let folder = run_html(&dir, "2", &dir);
    assert!(String::from_utf8_lossy(&folder.stderr).contains("is a folder"), "{folder:?}");
    let missing = run_html(&dir, "2", &dir.join("no/such/place.html"));
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.contains("does not exist") && err.contains("no/such"), "{err}");
    // More than an hour of frames: refused before the run, with the limit named.
    let long = run_html(&dir, "3601", &dir.join("long.html"));
    let err = String::from_utf8_lossy(&long.stderr);
    assert!(err.contains("3600 s") && long.status.code() == Some(1), "{err}");
    assert!(!dir.join("long.html").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The Chromium binary, if there is one.
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser"] {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

fn headless(browser: &Path, profile: &Path, extra: &[&str], url: &str) -> Output {
    let profile = format!("--user-data-dir={}", profile.display());
    let mut args = vec![
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--no-first-run",
        "--force-device-scale-factor=1",
        profile.as_str(),
        // Virtual time: the page's scripts run, then the dump or screenshot is taken.
        "--virtual-time-budget=5000",
    ];
    args.extend_from_slice(extra);
    args.push(url);
    // A browser that hangs fails the test after two minutes instead of stalling CI.
    let mut child = Command::new(browser)
        .args(&args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            v
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let deadline = Instant::now() + Duration::from_secs(120);
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 120 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    Output { status, stdout: out.join().unwrap(), stderr: err.join().unwrap() }
}

/// An RGB screenshot.
struct Image {
    w: usize,
    h: usize,
    rgb: Vec<[u8; 3]>,
}

impl Image {
    fn read(path: &Path) -> Image {
        let mut decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
        decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        let channels = match info.color_type {
            png::ColorType::Rgb => 3,
            png::ColorType::Rgba => 4,
            other => panic!("unexpected PNG colour type {other:?}"),
        };
        let (w, h) = (info.width as usize, info.height as usize);
        let mut rgb = Vec::with_capacity(w * h);
        for y in 0..h {
            let line = &buf[y * info.line_size..];
            for x in 0..w {
                let p = &line[x * channels..];
                rgb.push([p[0], p[1], p[2]]);
            }
        }
        Image { w, h, rgb }
    }

    fn at(&self, x: f64, y: f64) -> [u8; 3] {
        let (x, y) = (x.floor() as usize, y.floor() as usize);
        assert!(x < self.w && y < self.h, "({x}, {y}) is outside the {}x{} shot", self.w, self.h);
        self.rgb[y * self.w + x]
    }

    /// Whether some pixel within `r` of (x, y) satisfies `f`.
    fn near(&self, x: f64, y: f64, r: i32, f: impl Fn([u8; 3]) -> bool) -> bool {
        (-r..=r).any(|dy| (-r..=r).any(|dx| f(self.at(x + dx as f64, y + dy as f64))))
    }
}

/// The page's world-to-screen transform, computed here from the geometry as
/// `emu/src/trace/html.rs` states it: the bounds of arenas and every recorded position, fitted
/// with the margin, centred, y up.
struct View {
    scale: f64,
    cx: f64,
    cy: f64,
}

impl View {
    fn px(&self, x_mm: f64, y_mm: f64) -> (f64, f64) {
        (
            WORLD_LEFT_PX + WORLD_W_PX / 2.0 + (x_mm - self.cx) * self.scale,
            WORLD_TOP_PX + WORLD_H_PX / 2.0 - (y_mm - self.cy) * self.scale,
        )
    }
}

fn close(a: [u8; 3], b: [u8; 3], tol: i32) -> bool {
    a.iter().zip(b).all(|(&p, q)| (p as i32 - q as i32).abs() <= tol)
}

#[test]
fn the_page_renders_in_headless_chromium_with_the_arena_and_robots_where_they_are() {
    let Some(browser) = chromium() else {
        let require = std::env::var("ROBO80_REQUIRE_DATA").is_ok_and(|v| v == "1");
        assert!(!require, "ROBO80_REQUIRE_DATA=1 but chromium is not on PATH");
        eprintln!("replay_page: chromium not found on PATH; the browser test is skipped");
        return;
    };
    let dir = temp("chromium");
    let page = dir.join("replay.html");
    let seconds = 10;
    let out = run_html(&dir, &seconds.to_string(), &page);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // Open it at 6.5 s: trails behind the robots, the robots away from their start.
    let at_s = 6.5;
    let url = format!("file://{}#t={at_s}", page.display());

    let dom = headless(&browser, &dir.join("profile-dom"), &["--dump-dom"], &url);
    let dom = String::from_utf8_lossy(&dom.stdout).into_owned();
    assert!(dom.contains("data-state=\"rendered\""), "the page did not render: {dom:.2000}");
    assert!(dom.contains("<pre id=\"errors\"></pre>"), "errors on the page: {}", errors(&dom));
    let html_tag = dom.find("<html").map(|i| &dom[i..i + dom[i..].find('>').unwrap_or(0)]);
    assert!(!html_tag.unwrap_or("").contains("data-errors"), "errors: {}", errors(&dom));
    let frame = (at_s * 10.0) as u64;
    assert!(dom.contains(&format!("frame {} of {}", frame + 1, seconds * 10 + 1)), "{dom:.3000}");

    let shot = dir.join("shot.png");
    let arg = format!("--screenshot={}", shot.display());
    let o = headless(&browser, &dir.join("profile-shot"), &[&arg, "--window-size=1280,900"], &url);
    assert!(shot.is_file(), "no screenshot: {}", String::from_utf8_lossy(&o.stderr));
    let img = Image::read(&shot);

    // Where things are: the scenario's geometry, and a plain run of it to the frame's time.
    let scenario = Scenario::paper();
    let mut sim = Sim::new(&scenario, SimOptions::default()).unwrap();
    sim.run_until(Tstates(seconds * 8_000_000), |_| {});
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    let mut grow = |x: f64, y: f64| {
        x0 = x0.min(x);
        y0 = y0.min(y);
        x1 = x1.max(x);
        y1 = y1.max(y);
    };
    let mut ellipses = Vec::new();
    for a in &sim.world.arenas {
        let ArenaShape::Ellipse { centre, semi_x_mm, semi_y_mm } = a.shape else {
            panic!("the paper's arenas are ellipses")
        };
        grow(centre.x - semi_x_mm, centre.y - semi_y_mm);
        grow(centre.x + semi_x_mm, centre.y + semi_y_mm);
        ellipses.push((centre, semi_x_mm, semi_y_mm));
    }
    for p in &sim.poses {
        grow(p.x_mm, p.y_mm);
    }
    for b in &sim.world.robots {
        grow(b.pose.x_mm, b.pose.y_mm);
    }
    let scale = ((WORLD_W_PX - 2.0 * WORLD_MARGIN_PX) / (x1 - x0))
        .min((WORLD_H_PX - 2.0 * WORLD_MARGIN_PX) / (y1 - y0));
    let view = View { scale, cx: (x0 + x1) / 2.0, cy: (y0 + y1) / 2.0 };
    let mut at = Sim::new(&scenario, SimOptions::default()).unwrap();
    at.run_until(Tstates(frame * 800_000), |_| {});

    // The walls: dark pixels on each ellipse (a robot against the wall may hide a few).
    let dark = |p: [u8; 3]| p.iter().all(|&c| c < 90);
    for (i, (c, a, b)) in ellipses.iter().enumerate() {
        let n = 72;
        let hits = (0..n)
            .filter(|k| {
                let th = *k as f64 / n as f64 * std::f64::consts::TAU;
                let (x, y) = view.px(c.x + a * th.cos(), c.y + b * th.sin());
                img.near(x, y, 2, dark)
            })
            .count();
        assert!(hits >= n * 9 / 10, "arena {i}: wall found at {hits} of {n} points");
    }
    // And nothing where there is nothing: the gap between the arenas and a corner outside
    // them are blank.
    let (gx, gy) = view.px(0.0, 0.0);
    assert!(img.at(gx, gy).iter().all(|&v| v >= 250), "the gap between the arenas is not blank");
    let (cx, cy) = view.px(x0 + 30.0, y1 - 30.0);
    assert!(img.at(cx, cy).iter().all(|&v| v >= 250), "the corner outside the arenas is not blank");

    // The robots: their body colour at four points inside each footprint (off the heading
    // line) at the pose a plain run has at that time.
    let colours = [[0xd6, 0x27, 0x28], [0x1f, 0x77, 0xb4]];
    for (i, body) in at.world.robots.iter().enumerate() {
        let ch = body.chassis;
        let len = ch.front_x_mm - ch.back_x_mm;
        for (bx, by) in [(0.25, 0.25), (0.25, -0.25), (0.75, 0.25), (0.75, -0.25)] {
            let p = body
                .pose
                .to_world(robo80_emu::world::DVec2::new(ch.back_x_mm + bx * len, by * ch.width_mm));
            let (x, y) = view.px(p.x, p.y);
            let got = img.at(x, y);
            assert!(
                close(got, colours[i], 40),
                "robot {i} at ({:.0}, {:.0}) mm: pixel ({x:.0}, {y:.0}) is {got:?}, not its colour",
                p.x,
                p.y
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The text of `#errors` in a DOM dump.
fn errors(dom: &str) -> &str {
    let start = dom.find("<pre id=\"errors\">").map_or(0, |i| i + 17);
    let end = dom[start..].find("</pre>").map_or(dom.len(), |i| start + i);
    &dom[start..end]
}
