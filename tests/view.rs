//! `ballast view` end to end: the page of a recorded fill, driven in headless Chromium (it
//! loads every frame, logs no error and fetches nothing, the particles move between the first
//! and the last frame, hovering a particle names it, the wheel zooms, a drag pans, play plays),
//! the page served over HTTP by `--serve`, and bad requests.
//!
//! The browser test installs what it needs when it is missing: Debian's chromium
//! (`scripts/install-chromium.sh`) and the Node driver playwright-core
//! (`scripts/browser-env.sh`, into the target's test folder).

mod common;
use common::*;
use mbs_io::record::RecordReader;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const CHROMIUM: &str = "/usr/bin/chromium";

// a fill of box-test1 to 0.3 s, a frame every 0.02 s (16 frames), with its contacts
fn recorded(name: &str) -> PathBuf {
    recorded_fill(&scratch(name), "0.02").join("record.xva")
}

// the browser and the driver's node_modules, installed if missing
fn browser_env() -> PathBuf {
    let missing = |tool: &str| Command::new(tool).arg("--version").output().is_err();
    if !Path::new(CHROMIUM).is_file() || missing("node") || missing("npm") {
        script("install-chromium.sh", &[]);
    }
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("browser-env");
    PathBuf::from(script("browser-env.sh", &[&arg(&dir)]))
}

fn png_bytes(path: &Path) -> usize {
    std::fs::metadata(path)
        .map(|m| m.len() as usize)
        .unwrap_or(0)
}

#[test]
fn the_page_of_a_recorded_fill_plays_in_headless_chromium() {
    let modules = browser_env();
    let rec = recorded("view-fill");
    let out = scratch("view-out");
    let text = ok(&["view", &arg(&rec), "--out", &arg(&out)]);
    assert!(text.contains("embedded    16 of 16 frames"), "{text}");
    assert!(
        text.contains("fill.csv"),
        "the fill's series is plotted: {text}"
    );
    let page = out.join("view.html");
    // the particle to hover: the middle one of the last frame, where the recording has it
    let mut r = RecordReader::open(&rec).unwrap();
    let last = r.frame(r.len() - 1).unwrap();
    let i = last.id.len() / 2;
    let (x, y, id) = (last.pose[i][0], last.pose[i][1], last.id[i]);
    let speed = last.velocity[i][0].hypot(last.velocity[i][1]);
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("view");
    std::fs::create_dir_all(&shots).unwrap();
    let o = Command::new("node")
        .arg(root().join("tests/browser/view.js"))
        .args([CHROMIUM, &arg(&page), &arg(&shots)])
        .arg(format!("{{\"x\": {x}, \"y\": {y}}}"))
        .env("NODE_PATH", &modules)
        .output()
        .expect("node runs");
    assert!(
        o.status.success(),
        "the driver failed:\n{}\n{}",
        stdout(&o),
        stderr(&o)
    );
    let v: serde_json::Value = serde_json::from_str(stdout(&o).trim()).unwrap();
    // the page loaded every frame, said nothing wrong, and fetched nothing
    assert_eq!(v["frameCount"], r.len(), "{v}");
    assert_eq!(v["errors"], serde_json::json!([]), "{v}");
    let requests = v["requests"].as_array().unwrap();
    assert!(
        requests
            .iter()
            .all(|u| u.as_str().unwrap().starts_with("file://")),
        "{requests:?}"
    );
    // scrubbed to the last frame, the particles' region of the canvas differs from the first's
    assert_eq!(v["frameAfterScrub"], r.len() - 1);
    let (first, lastshot) = (
        v["firstShot"].as_str().unwrap(),
        v["lastShot"].as_str().unwrap(),
    );
    assert!(v["box"]["width"].as_f64().unwrap() > 100.0, "{}", v["box"]);
    assert!(png_bytes(Path::new(first)) > 1000);
    assert_ne!(
        std::fs::read(first).unwrap(),
        std::fs::read(lastshot).unwrap()
    );
    // hovering the particle names it
    let hover = &v["hover"];
    assert_eq!(hover["hidden"], false, "{v}");
    assert_eq!(hover["visible"], true, "{v}");
    let said = hover["text"].as_str().unwrap();
    assert!(
        said.starts_with(&format!("id {id} ")),
        "{said} (expected id {id})"
    );
    // and its speed, to the 4 digits shown
    let shown: f64 = said
        .split("speed ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or(f64::NAN);
    assert!(
        (shown - speed).abs() <= 1e-3 * speed,
        "{said}: speed {speed}"
    );
    assert!(said.contains(" force "), "{said}");
    assert_eq!(v["particleAt"]["id"], id);
    assert_eq!(v["particleAt"]["index"], i);
    assert_eq!(v["hoverOff"], true);
    // the wheel zoomed in about the pointer, the drag panned by its 60 px
    assert!(v["zoom"].as_f64().unwrap() > 1.2, "{v}");
    assert!(v["zoomKeptPoint"].as_f64().unwrap() < 1.0, "{v}");
    let pan = v["pan"].as_array().unwrap();
    assert!((pan[0].as_f64().unwrap() - 60.0).abs() < 1.0, "{pan:?}");
    assert!(pan[1].as_f64().unwrap().abs() < 1.0, "{pan:?}");
    // play advanced the frames, pause stopped them
    assert!(v["playedTo"].as_u64().unwrap() >= 2, "{v}");
    assert_eq!(
        (v["playing"].as_bool(), v["pausedPlaying"].as_bool()),
        (Some(true), Some(false))
    );
    let legends: Vec<&str> = v["legends"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    for (l, word) in legends
        .iter()
        .zip(["speed", "fraction", "vertex count", "force factor"])
    {
        assert!(l.starts_with(word), "{legends:?}");
    }
    // the curves computed from the frames and the fill's series are offered for the plots
    let choices = v["plotChoices"].to_string();
    for name in ["kinetic energy", "mean speed", "contacts", "[fill.csv]"] {
        assert!(choices.contains(name), "{name}: {choices}");
    }
    assert!(
        v["note"]
            .as_str()
            .unwrap()
            .starts_with("16 of the recording's 16 frames"),
        "{}",
        v["note"]
    );
    assert!(png_bytes(Path::new(v["screenshot"].as_str().unwrap())) > 10_000);
}

#[test]
fn view_serves_the_page_on_the_loopback_address_and_refuses_bad_requests() {
    let rec = recorded("view-serve");
    let out = scratch("view-serve-out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ballast"))
        .args(["view", &arg(&rec), "--increment", "4", "--to", "0.2"])
        .args(["--serve", "--port", "0", "--out", &arg(&out)])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let mut said = String::new();
    let url = loop {
        let line = lines
            .next()
            .expect("the command says where it serves")
            .unwrap();
        said.push_str(&line);
        said.push('\n');
        if let Some(rest) = line.strip_prefix("serving     http://") {
            break rest.split('/').next().unwrap().to_string();
        }
    };
    // frames at 0, 0.08 and 0.16 s of those to 0.2 s
    assert!(said.contains("embedded    3 of 16 frames"), "{said}");
    assert!(url.starts_with("127.0.0.1:"), "{url}");
    let get = |request: &str| {
        let mut s = std::net::TcpStream::connect(&url).unwrap();
        s.write_all(request.as_bytes()).unwrap();
        let mut text = String::new();
        s.read_to_string(&mut text).unwrap();
        text
    };
    let page = get("GET / HTTP/1.1\r\nHost: localhost\r\n\r\n");
    let _ = child.kill();
    let _ = child.wait();
    assert!(
        page.starts_with("HTTP/1.1 200 OK"),
        "{}",
        &page[..200.min(page.len())]
    );
    assert!(page.contains("window.viewer ="));
    let on_disk = std::fs::read_to_string(out.join("view.html")).unwrap();
    assert!(page.ends_with(&on_disk));
    // bad requests
    let o = ballast(&["view", &arg(&rec), "--increment", "0", "--out", &arg(&out)]);
    assert_eq!(o.status.code(), Some(1));
    let o = ballast(&["view", &arg(&rec), "--from", "7", "--out", &arg(&out)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no frame between"), "{}", stderr(&o));
    let o = ballast(&["view", &arg(&rec), "--port", "9", "--out", &arg(&out)]);
    assert_eq!(o.status.code(), Some(2), "--port needs --serve");
    let o = ballast(&[
        "view",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not a recording"), "{}", stderr(&o));
}
