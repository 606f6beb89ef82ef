//! A container of main-system outlines instead of the hard box (`[ballast.container]`): the
//! library's track bed fills and comes to rest inside it; a model with both a box and a
//! container, or a container naming a body without an outline, is refused with the key
//! located; and the box models fill exactly as before.

use mbs_ballast::container::outlines_at_rest;
use mbs_ballast::metrics;
use mbs_ballast::stages::{FillStop, fill};
use mbs_ballast::{Ballast, BallastSection, BallastSetup};
use mbs_core::Vec2;
use mbs_core::geometry::point_in_polygon;
use mbs_models::{LoadOptions, LoadedModel, ModelError, SectionRegistry};
use std::path::{Path, PathBuf};

fn library() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/library")
}

fn options() -> LoadOptions {
    LoadOptions {
        sections: SectionRegistry::new().with(BallastSection),
        ..Default::default()
    }
}

// a model file's text, as if it lay in the library (its geometry file is test1.bst there)
fn load_text(text: &str) -> Result<LoadedModel, ModelError> {
    mbs_models::load_str(text, &library().join("container-test.toml"), &options())
}

// a small container: a floor slab and two walls, named in `[ballast.container]`
const BED: &str = r#"version = 1
[model]
name = "small container"
[[bodies]]
name = "floor"
mass = 0.0
inertia = 0.0
outline = [[-0.6, -0.1], [0.6, -0.1], [0.6, 0.0], [-0.6, 0.0]]
contact = "horizontal_wall"
[[bodies]]
name = "left"
mass = 0.0
inertia = 0.0
outline = [[-0.6, 0.0], [-0.5, 0.0], [-0.5, 0.5], [-0.6, 0.5]]
contact = "vertical_wall"
[[bodies]]
name = "right"
mass = 0.0
inertia = 0.0
outline = [[0.5, 0.0], [0.6, 0.0], [0.6, 0.5], [0.5, 0.5]]
contact = "vertical_wall"
[[joints]]
name = "floor.joint"
body = "floor"
chain = [{ tc = "u", value = 0.0 }]
[[joints]]
name = "left.joint"
body = "left"
chain = [{ tc = "u", value = 0.0 }]
[[joints]]
name = "right.joint"
body = "right"
chain = [{ tc = "u", value = 0.0 }]
"#;

// the [ballast] section of the small container, with `extra` tables after the container
fn section(bodies: &str, extra: &str) -> String {
    format!(
        r#"[ballast]
geometry_file = "test1.bst"
seed = 3
[ballast.container]
bodies = {bodies}
interior = {{ u_lo = -0.5, u_hi = 0.5, bottom = 0.0, top = 1.5 }}
{extra}[ballast.infill]
count = 20
width = 0.9
bottom = 0.02
gap = 0.01
[ballast.contact.particle]
frequency = 100.0
damping_ratio = 0.3
friction = 0.5
"#
    )
}

// the 1-based line of the first line of `text` that starts with `start`
fn line_of(text: &str, start: &str) -> usize {
    1 + text
        .lines()
        .position(|l| l.starts_with(start))
        .unwrap_or_else(|| panic!("no line starts with {start:?}"))
}

#[test]
fn a_medium_fills_a_container_of_outlines_and_comes_to_rest_inside_it() {
    let m = mbs_models::load_with(&library().join("track-bed-container.toml"), &options())
        .unwrap_or_else(|e| panic!("{e}"));
    let setup = m.section::<BallastSetup>().unwrap();
    let container = setup.params.container.clone().expect("a container");
    // the section adds no bodies: the model's are the file's five
    assert_eq!(m.model.bodies.len(), 5);
    assert!(m.model.body_id("box.bottom").is_none());
    let interior = container.interior;
    let mut sim = m.simulation().unwrap();
    let report = fill(&mut sim, m.options.end_time, &mut ()).unwrap();
    assert!(
        matches!(report.stop, FillStop::AtRest(_)),
        "not at rest by {} s: {report}",
        report.time
    );
    assert_eq!(report.particles, setup.params.infill.count);
    let medium = sim.find::<Ballast>().unwrap();
    let (b, x) = sim.with_coords(medium);
    let outlines = outlines_at_rest(&m.model, &container.bodies);
    assert_eq!(outlines.len(), container.bodies.len());
    // every particle inside the interior's u range, above the floor, outside every outline of
    // the container (up to a penetration of a few millimetres)
    let tol = 0.005;
    let mut on_slopes = 0;
    for i in 0..b.len() {
        let c = Vec2::new(x.q[3 * i], x.q[3 * i + 1]);
        let world = metrics::world_polygon(&b.shapes()[i], x.q, i).unwrap();
        for p in &world {
            assert!(
                interior.u_lo - tol <= p.x && p.x <= interior.u_hi + tol,
                "particle {i} reaches u = {} m, outside the interior",
                p.x
            );
            assert!(
                p.y >= interior.bottom - tol,
                "particle {i} reaches w = {} m, below the floor",
                p.y
            );
        }
        for (name, o) in &outlines {
            assert!(
                !point_in_polygon(o, c),
                "particle {i} has its centre {c:?} inside {name}"
            );
        }
        // above a shoulder: outside the flat floor |u| < 1 m
        if c.x.abs() > 1.05 {
            on_slopes += 1;
        }
    }
    assert!(
        on_slopes >= 20,
        "only {on_slopes} grains rest on the slopes"
    );
    // the measures over the interior leave the shoulders' area out of the pore space
    let s = &report.structure;
    assert!(
        (0.1..0.3).contains(&s.porosity) && (0.3..0.75).contains(&s.top_level),
        "porosity {}, top level {} m",
        s.porosity,
        s.top_level
    );
    let plain = metrics::structure_above(b, x.q, interior.u_lo, interior.u_hi, interior.bottom);
    assert_eq!(plain.top_level, s.top_level);
    assert!(
        plain.occupied_area > s.occupied_area && plain.porosity > s.porosity,
        "{} m^2 with the shoulders, {} m^2 without",
        plain.occupied_area,
        s.occupied_area
    );
    assert_eq!(metrics::structure_in_box(&sim, medium), *s);
}

#[test]
fn a_model_with_both_box_and_container_is_refused_with_the_key_located() {
    let box_ = "[ballast.box]\nwidth = 1.0\nheight = 1.0\nwall_thickness = 0.1\n";
    let text = format!("{BED}{}", section(r#"["floor", "left", "right"]"#, box_));
    let e = load_text(&text).unwrap_err().to_string();
    let line = line_of(&text, "[ballast.container]");
    assert!(
        e.contains(&format!(":{line}:"))
            && e.contains("ballast.container")
            && e.contains("not both"),
        "{e}"
    );
    // and one of them is required
    let neither = format!(
        "{BED}[ballast]\ngeometry_file = \"test1.bst\"\n[ballast.infill]\ncount = 2\nwidth = 0.5\n[ballast.contact.particle]\nfrequency = 100.0\ndamping_ratio = 0.3\n"
    );
    let e = load_text(&neither).unwrap_err().to_string();
    assert!(e.contains("[container]") && e.contains("[box]"), "{e}");
    // a model's container replaces the box of the .blt file it takes its parameters from
    let over_blt = format!(
        "{BED}[ballast]\nparameters = \"box.blt\"\n[ballast.container]\nbodies = [\"floor\", \"left\", \"right\"]\ninterior = {{ u_lo = -0.5, u_hi = 0.5, bottom = 0.0, top = 1.5 }}\n"
    );
    let m = load_text(&over_blt).unwrap_or_else(|e| panic!("{e}"));
    let p = &m.section::<BallastSetup>().unwrap().params;
    assert!(p.box_.is_none() && p.container.is_some());
    assert_eq!(m.model.bodies.len(), 3);
}

#[test]
fn a_container_naming_a_body_without_an_outline_is_refused() {
    let bare = "[[bodies]]\nname = \"bare\"\nmass = 1.0\ninertia = 1.0\n[[joints]]\nname = \"bare.joint\"\nbody = \"bare\"\nchain = [{ tc = \"u\", value = 0.0 }]\n";
    let text = format!(
        "{BED}{bare}{}",
        section("[\n  \"floor\",\n  \"bare\",\n]", "")
    );
    let e = load_text(&text).unwrap_err().to_string();
    let line = line_of(&text, "  \"bare\"");
    assert!(
        e.contains(&format!(":{line}:"))
            && e.contains("ballast.container.bodies[1]")
            && e.contains("\"bare\" has no contact outline"),
        "{e}"
    );
    // a name that is no body at all is refused naming the bodies with an outline
    let text = format!("{BED}{}", section(r#"["floor", "lid"]"#, ""));
    let e = load_text(&text).unwrap_err().to_string();
    assert!(
        e.contains("ballast.container.bodies[1]")
            && e.contains("\"lid\" is not a body of the model")
            && e.contains("floor, left, right"),
        "{e}"
    );
}

#[test]
fn an_infill_that_starts_inside_an_outline_of_the_container_is_refused() {
    // the infill's lowest row at w = 0.02 m over u in [-0.45, 0.45] meets a block on the floor
    let block = "[[bodies]]\nname = \"block\"\nmass = 0.0\ninertia = 0.0\noutline = [[0.3, 0.0], [0.5, 0.0], [0.5, 0.1], [0.3, 0.1]]\ncontact = \"horizontal_wall\"\n[[joints]]\nname = \"block.joint\"\nbody = \"block\"\nchain = [{ tc = \"u\", value = 0.0 }]\n";
    let text = format!(
        "{BED}{block}{}",
        section(r#"["floor", "left", "right", "block"]"#, "")
    );
    let e = load_text(&text).unwrap_err().to_string();
    assert!(
        e.contains("ballast.infill.bottom") && e.contains("\"block\""),
        "{e}"
    );
    // the small container without the block fills: no box bodies, the infill on the interior
    let text = format!("{BED}{}", section(r#"["floor", "left", "right"]"#, ""));
    let m = load_text(&text).unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = m.model.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["floor", "left", "right"]);
    let mut sim = m.simulation().unwrap();
    let medium = sim.find::<Ballast>().unwrap();
    let (b, x) = sim.with_coords(medium);
    for i in 0..b.len() {
        let r = b.shapes()[i].radius;
        assert!(x.q[3 * i].abs() <= 0.45 + r && x.q[3 * i + 1] > 0.02);
    }
    fill(&mut sim, 0.05, &mut ()).unwrap();
}

#[test]
fn the_box_models_fill_exactly_as_before() {
    let m = mbs_models::load_with(&library().join("box-test1.toml"), &options()).unwrap();
    // the box's three bodies, as the hard box has always made them
    let names: Vec<&str> = m.model.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["box.left", "box.right", "box.bottom"]);
    let setup = m.section::<BallastSetup>().unwrap();
    assert!(setup.params.container.is_none());
    let b = setup.params.box_.as_ref().unwrap();
    assert_eq!(
        (b.width, b.height, b.wall_thickness, b.shift),
        (1.0, 2.0, 0.2, 0.0)
    );
    let bottom = m.model.bodies[2].surface.as_ref().unwrap();
    let v: Vec<[f64; 2]> = bottom
        .outline
        .vertices()
        .iter()
        .map(|p| [p.x, p.y])
        .collect();
    assert_eq!(v, [[-0.7, -0.2], [0.7, -0.2], [0.7, 0.0], [-0.7, 0.0]]);
    // the motion of a short fill to 0.3 s, to the bit (pinned before containers existed,
    // c62b8d148b828e22, and again when the automatic step became velocity Verlet's own, 0.963
    // times the step before)
    let mut sim = m.simulation().unwrap();
    fill(&mut sim, 0.3, &mut ()).unwrap();
    assert_eq!(format!("{:016x}", sim.motion_hash()), "6a977d8cbcf1a185");
    // the .blt-based box model still reads its box from the .blt file
    let m = mbs_models::load_with(&library().join("box-from-blt.toml"), &options()).unwrap();
    let setup = m.section::<BallastSetup>().unwrap();
    assert!(setup.params.box_.is_some() && setup.params.container.is_none());
}
