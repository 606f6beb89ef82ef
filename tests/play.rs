//! `ballast play` end to end: a recorded fill played to PNG frames and an animated GIF (every
//! K-th frame, between two times), the MP4's note when ffmpeg is missing, and bad requests.

mod common;
use common::*;

// a fill of box-test1 to 0.3 s, a frame every 0.02 s (16 frames)
fn recorded(name: &str) -> std::path::PathBuf {
    let out = scratch(name);
    ok(&[
        "fill",
        &arg(&library("box-test1.toml")),
        "--until",
        "0.3",
        "--record-interval",
        "0.02",
        "--out",
        &arg(&out),
    ]);
    out.join("record.xva")
}

fn gif_frames(path: &std::path::Path) -> (usize, u16, u16) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(std::fs::File::open(path).unwrap()).unwrap();
    let (w, h) = (d.width(), d.height());
    let mut n = 0;
    while d.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    (n, w, h)
}

#[test]
fn a_recorded_fill_plays_every_second_frame_to_pngs_and_an_animated_gif() {
    let rec = recorded("play-fill");
    let out = scratch("play-out");
    let text = ok(&[
        "play",
        &arg(&rec),
        "--increment",
        "2",
        "--width",
        "400",
        "--out",
        &arg(&out),
    ]);
    assert!(
        text.contains("played      8 frames from t = 0.0000 s to 0.280"),
        "{text}"
    );
    let frames: Vec<_> = (0..8)
        .map(|k| out.join(format!("frames/frame-{k:05}.png")))
        .collect();
    assert!(frames.iter().all(|p| p.is_file()));
    assert!(!out.join("frames/frame-00008.png").exists());
    // the grains moved between the first and the last frame
    assert_ne!(
        std::fs::read(&frames[0]).unwrap(),
        std::fs::read(&frames[7]).unwrap()
    );
    let (n, w, _) = gif_frames(&out.join("animation.gif"));
    assert_eq!((n, w), (8, 400));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["report"]["frames"], 8);
    // without ffmpeg on the PATH, the MP4 is missing and the command says how to get it
    if which_ffmpeg().is_none() {
        assert!(json["report"]["mp4"].is_null());
        assert!(
            json["report"]["mp4_note"]
                .as_str()
                .unwrap()
                .contains("scripts/install-ffmpeg.sh")
        );
    } else {
        assert!(out.join("animation.mp4").is_file());
    }
}

fn which_ffmpeg() -> Option<std::path::PathBuf> {
    std::env::var_os("PATH").and_then(|p| {
        std::env::split_paths(&p)
            .map(|d| d.join("ffmpeg"))
            .find(|f| f.is_file())
    })
}

#[test]
fn play_keeps_to_the_times_asked_and_refuses_bad_requests() {
    let rec = recorded("play-window");
    let out = scratch("play-window-out");
    let text = ok(&[
        "play",
        &arg(&rec),
        "--from",
        "0.1",
        "--to",
        "0.2",
        "--width",
        "300",
        "--out",
        &arg(&out),
    ]);
    // frames at 0.1 .. 0.2 s: the first steps past 0.10, 0.12, ..., 0.18 (0.20's lies past 0.2)
    assert!(text.contains("played      5 frames"), "{text}");
    let o = ballast(&["play", &arg(&rec), "--from", "5", "--out", &arg(&out)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("no frame between"), "{}", stderr(&o));
    let o = ballast(&["play", &arg(&rec), "--increment", "0", "--out", &arg(&out)]);
    assert_eq!(o.status.code(), Some(1));
    let o = ballast(&[
        "play",
        &arg(&library("box-test1.toml")),
        "--out",
        &arg(&out),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not a recording"), "{}", stderr(&o));
}

#[test]
fn play_colours_by_preset_or_by_three_channels_and_refuses_a_bad_channel() {
    let rec = recorded("play-colours");
    let frame0 = |out: &std::path::Path| std::fs::read(out.join("frames/frame-00000.png")).unwrap();
    let mut pictures = Vec::new();
    for (name, flags) in [
        ("force", vec![]),
        ("speed", vec!["--colour", "speed"]),
        ("fraction", vec!["--colour", "fraction"]),
        (
            "channels",
            vec![
                "--red",
                "force",
                "--green",
                "random",
                "--blue",
                "speed:0:0.5",
            ],
        ),
    ] {
        let out = scratch(&format!("play-colour-{name}"));
        let (r, o) = (arg(&rec), arg(&out));
        let mut a = vec!["play", &r, "--to", "0.1", "--width", "300"];
        a.extend(flags);
        a.extend(["--out", &o]);
        ok(&a);
        pictures.push(frame0(&out));
    }
    // four colourings, four different pictures of the same frame
    for i in 0..4 {
        for j in i + 1..4 {
            assert_ne!(pictures[i], pictures[j], "colourings {i} and {j}");
        }
    }
    let out = scratch("play-colour-bad");
    let o = ballast(&[
        "play",
        &arg(&rec),
        "--red",
        "heat",
        "--green",
        "force",
        "--blue",
        "force",
        "--out",
        &arg(&out),
    ]);
    // refused by the command line, before the recording is read
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("invalid value 'heat' for '--red <SPEC>'"),
        "{}",
        stderr(&o)
    );
}
