//! `mbs-models`: model files. The TOML schema users write ([`schema`]), loading with located
//! errors ([`load`], [`load_str`], [`ModelError`]), and URDF import ([`urdf`]).
//!
//! The pipeline is `text -> schema (serde) -> compile -> mbs_core::Model`, like MuJoCo's
//! `xml -> spec -> compile -> mjModel`. The schema is what the file says; compiling resolves
//! names, checks values and imports URDF files; the core model is what runs.
//!
//! # The file format (version 1)
//!
//! Units are SI: lengths in m, masses in kg, times in s, angles in rad (a key ending in `_deg`
//! takes degrees instead), forces in N. Points and vectors are `[u, w]` pairs in the model
//! plane (`u` horizontal, `w` vertical, against gravity), exactly two numbers. Numbers are
//! finite and within the ranges of [`limits`] (a coordinate within 100 km, a mass up to
//! 1e12 kg, an end time up to 1e12 s); a chain has at least one element. Every table rejects
//! unknown keys, and every error names the file, the line, the column and the element:
//!
//! ```text
//! models/library/arm.toml:12:5: joints[0] ("arm").chain[1].drive: unknown drive "lift" (known: "swing")
//! ```
//!
//! A complete example, with every section:
//!
//! ```toml
//! version = 1                       # required, first
//!
//! [model]
//! name = "tine on a spring"
//! plane = "XZ"                      # "YZ" (default), "XZ" or "XY"; u, w = X, Z here
//! gravity = [0.0, -9.81]            # m/s^2, the default
//! description = "free text"         # optional
//!
//! [[bodies]]
//! name = "tine"                     # unique; "base" is reserved
//! mass = 12.0                       # kg, >= 0
//! inertia = 0.35                    # kg m^2 about the centre of mass, >= 0
//! com = [0.0, -0.2]                 # m, body frame; default [0, 0]
//! outline = [[-0.02, -0.45], [0.02, -0.45], [0.04, 0.0], [-0.04, 0.0]]  # m, body frame, CCW
//! contact = "external"              # or "vertical_wall", "horizontal_wall"; needs an outline
//!
//! [[joints]]
//! name = "tine_joint"
//! body = "tine"                     # the child
//! parent = "base"                   # a body name or "base" (default)
//! chain = [
//!   { tc = "w", value = 0.5 },                           # constant translation along w (m)
//!   { rc_deg = 10 },                                     # constant rotation (or rc = rad)
//!   { tt = "w", drive = "penetrate" },                   # translation prescribed by a drive
//!   { tv = "u", dof = "x", initial = 0.0, rate = 0.0 },  # translational dof (m, m/s)
//!   { rv = true, dof = "phi", initial_deg = 5 },         # rotational dof (rad, rad/s)
//!   { rt = true, drive = "wiggle" },                     # rotation prescribed by a drive
//! ]
//!
//! [[drives]]
//! name = "penetrate"
//! kind = "smooth_step"              # from `from` to `to` between `start` and `end` (s)
//! start = 0.1
//! end = 0.4
//! to = -0.3                         # m for a tt, rad for an rt; `from` defaults to 0
//!
//! [[drives]]
//! name = "wiggle"
//! kind = "sum"
//! terms = [
//!   { kind = "sine", amplitude = 0.01, frequency = 35.0 },   # rad, Hz; phase (rad), offset
//!   { kind = "table", points = [[0.0, 0.0], [1.0, 0.1]] },   # [t (s), value], t increasing
//! ]
//!
//! [[forces]]
//! name = "holder"
//! kind = "point_spring_damper"
//! body_a = "base"                   # a body or "base"
//! point_a = [0.0, 1.0]              # m, in body A's frame (absolute for the base)
//! body_b = "tine"
//! point_b = [0.0, 0.0]              # m, in body B's frame
//! stiffness = 2.0e5                 # N/m
//! damping = 500.0                   # N s/m
//! # free_length = 0.5               # m; default: the distance at t = 0
//! preload = 0.0                     # N
//!
//! [[forces]]
//! name = "centring"
//! kind = "joint_spring_damper"      # on one dof: f = -k (q - free_value) - c q' + preload
//! dof = "x"
//! stiffness = 1.0e4                 # N/m (N m/rad on a rotation)
//! damping = 50.0                    # N s/m (N m s/rad)
//! free_value = 0.0                  # m (rad)
//! preload = 0.0                     # N (N m)
//!
//! [[forces]]
//! name = "push"
//! kind = "body_force"               # F(t) = s(t) force at `point`, M(t) = s(t) moment
//! body = "tine"
//! force = [100.0, 0.0]              # N
//! moment = 0.0                      # N m
//! point = [0.0, -0.4]               # m, body frame; default the centre of mass
//! frame = "world"                   # or "body" (turns with the body)
//! drive = "wiggle"                  # optional: s(t), dimensionless; default 1
//!
//! [[forces]]
//! name = "air"
//! kind = "body_damping"             # F = -linear v, M = -angular omega
//! body = "tine"
//! linear = 1.0                      # N s/m
//! angular = 0.1                     # N m s/rad
//!
//! [[forces]]
//! name = "hysteresis"
//! kind = "plugin"
//! library = "hysteretic_spring"     # bare name (searched) or a path relative to this file
//! element = "hysteretic_spring"     # the element's name inside the library
//! attach = [{ dof = "x" }]          # in the element's port order: { dof = .. } or { body = .. }
//! params = { stiffness = 1.0e4, damping = 10.0, yield_force = 50.0, free_value = 0.0 }
//!
//! [integrator]                      # every key optional; defaults: mbs_core::SimOptions
//! method = "bdf2"                   # symplectic-euler, velocity-verlet, implicit-euler, bdf2, park
//! jacobian = "block-diagonal"       # or "full", "none"
//! jacobian_update = "every-iteration"  # or "every-step"
//! step = 1.0e-4                     # s
//! # auto_step = 0.5                 # safety factor in (0, 1], explicit methods
//! end_time = 1.0                    # s
//! newton_tolerance = 1.0e-6         # relative to each dof's scale
//! newton_max_iterations = 12
//! max_halvings = 10
//!
//! [integrator.adaptive]             # optional, implicit methods only
//! tolerance = 1.0e-4                # relative local error
//! min_step = 1.0e-7                 # s
//! max_step = 1.0e-3                 # s
//!
//! [output]
//! every = 10                        # record every 10th step (default 1)
//! dofs = ["x", "phi"]               # default: all dofs (value and rate)
//! energy = true                     # kinetic and potential energy (J); default false
//!
//! [[urdf]]
//! file = "planar-arm.urdf"          # relative to this file, or package://NAME/...
//! package_paths = { arm = "." }     # package://arm/... -> ./...
//! parent = "base"                   # body the URDF's root link is fixed to
//! prefix = "arm_"                   # added to every imported name
//! offset = [0.0, 1.0]               # m, root link's frame in the parent's frame
//! angle_deg = 0.0                   # or angle (rad)
//!
//! [[stages]]                        # the stages a run chains, in order (see "Stages")
//! name = "press"                    # unique; ASCII letters, digits, `-` and `_`
//! kind = "load"                     # compiled by the registry of stage kinds, not here
//! # bodies = ["tine"]               # [[bodies]] this stage adds to the main system
//! duration = 0.5                    # any other key is the kind's
//!
//! [ballast]                         # a subsystem's section (here the Ballast subsystem's,
//!                                   # compiled by mbs-ballast's registered section compiler)
//! geometry_file = "test1.bst"       # geometry statistics, relative to this file
//! seed = 3                          # particle shapes and orientations
//! [ballast.box]
//! width = 1.0                       # m, filled area
//! height = 1.0                      # m
//! wall_thickness = 0.1              # m
//! [ballast.infill]
//! count = 10                        # particles
//! width = 0.9                       # m, centred at u = 0
//! [ballast.contact.particle]        # walls and bodies default to the same constants
//! frequency = 100.0                 # Hz, partial contact frequency k_c / (2 pi)
//! damping_ratio = 0.3
//! friction = 0.5
//! ```
//!
//! ## Chains
//!
//! A joint's `chain` is an array of inline tables, one elementary transformation each, applied
//! left to right from the parent's frame (docs/physics.md §1). Each element has exactly one *kind*
//! key; for translations its value is the axis of the frame reached so far (`"u"` or `"w"`),
//! rotations are always about the plane normal:
//!
//! | element | meaning | other keys |
//! |---|---|---|
//! | `{ tc = "u", value = 0.5 }` | constant translation (m) | `value` (required) |
//! | `{ rc = 0.3 }`, `{ rc_deg = 15 }` | constant rotation (rad, deg) | none |
//! | `{ tv = "w", dof = "z" }` | translational dof | `dof` (name), `initial` (m), `rate` (m/s) |
//! | `{ rv = true, dof = "phi" }` | rotational dof | `dof`, `initial` (rad) or `initial_deg`, `rate` (rad/s) or `rate_deg` |
//! | `{ tt = "u", drive = "squeeze" }` | driven translation (m) | `drive` (required) |
//! | `{ rt = true, drive = "swing" }` | driven rotation (rad) | `drive` (required) |
//!
//! A dof without `dof = "..."` is called `joint[i]`, with `i` the element's index in the chain.
//! A body whose chain has only constants is fixed (one `tc` is enough). A free body is
//! `[{ tv = "u", dof = "x" }, { tv = "w", dof = "z" }, { rv = true, dof = "phi" }]`.
//!
//! ## Drives
//!
//! | `kind` | value | keys |
//! |---|---|---|
//! | `constant` | `value` | `value` |
//! | `linear` | `offset + rate t` | `offset` (default 0), `rate` (unit/s) |
//! | `ramp` | linear from `from` to `to` between `start` and `end` (s) | `start`, `end`, `from` (default 0), `to` |
//! | `smooth_step` | quintic smoothstep, zero rate and acceleration at both ends | as `ramp` |
//! | `sine` | `offset + amplitude sin(2 pi frequency t + phase)` | `amplitude`, `frequency` (Hz), `phase` (rad, default 0), `offset` (default 0) |
//! | `table` | piecewise linear in `points = [[t, value], ...]`, t increasing | `points` |
//! | `sum` | the sum of `terms = [{ kind = ... }, ...]` (unnamed drives) | `terms` |
//!
//! Values are in the unit of what they drive: m for `tt`, rad for `rt`, a dimensionless factor
//! for a `body_force`.
//!
//! ## Points, frames and the centre of mass
//!
//! Outlines, `point_a`/`point_b` of a point spring-damper and `point` of a body force are given
//! in the **body frame** (the frame the joint chain reaches), like `com`. The core's elements
//! take points relative to the centre of mass; the loader converts (`point - com`). Points on
//! the base are absolute.
//!
//! ## Stages
//!
//! `[[stages]]` lists the stages a run chains (a fill, then a compaction, then a sleeper
//! placed on the settled medium, then a load, ...). This crate reads them generically: each
//! entry's `name`, `kind` and `bodies`, and every other key kept raw for the compiler of the
//! stage's kind ([`RawStage`], with [`RawStage::deserialize`] and [`RawStage::locate`] for
//! located errors); it knows no stage kind.
//!
//! A body listed in a stage's `bodies` is held out of the base model ([`LoadedModel::model`],
//! where a simulation starts) together with its joint and every force element that names it,
//! directly or through one of its dofs; such an element enters with the latest stage among
//! the bodies it names. Drives and the parts of the subsystems' sections are in every model.
//! [`LoadedModel::model_at`] is the model in force during a stage: the base model with the
//! bodies of that stage and the ones before it, numbered so that it extends the model of the
//! stage before ([`mbs_core::Model::extends`]). A body joins with its parent or after it, and
//! is added by one stage only. `[output] dofs` may name dofs of the base model only.
//!
//! ## Thickness
//!
//! The model is planar. Masses, inertias and forces are those of the modelled object or of a
//! slice of it of some out-of-plane thickness, as the user chooses; the library models say
//! which (`sleeper-on-springs.toml` is the whole sleeper, whose width is the thickness).
//! Stiffnesses, forces and a ballast bed in contact must use the same convention.
//!
//! # URDF import
//!
//! `[[urdf]]` includes a URDF file (read by urdf-rs 0.10, without any ROS helper: `package://`
//! is resolved through `package_paths`, falling back to `DIR/rest` and then `DIR/NAME/rest`
//! with `DIR` the directory of the file that holds the URI). Links become
//! bodies and joints become chains ([`urdf::import`] emits our schema, which is then compiled
//! with the rest of the file). Names get the include's `prefix`. The URDF's root link is fixed
//! to the include's `parent` at `offset` and `angle`; a joint called `<root>_mount` does that.
//!
//! Used:
//! * `link/inertial`: `mass`; `inertia` rotated to the world at q = 0 by `inertial/origin/rpy`
//!   and the link's frame, of which the component about the plane normal is kept (kg m^2,
//!   about the centre of mass); `inertial/origin/xyz` projected onto the plane is the centre
//!   of mass.
//! * `link/collision`: `origin` and `geometry` (box: its 8 corners; cylinder: two rims of
//!   [`urdf::CIRCLE_SAMPLES`] points about its local z; capsule: two end circles; sphere: a
//!   circle; mesh: the vertices of binary or ASCII `.stl` and of `.obj` files, with `scale`),
//!   projected onto the plane; the outline is their 2-D convex hull, counter-clockwise. A link
//!   without collision elements gets no outline. Other mesh formats are an error.
//! * `joint`: `type`, `parent`, `child`, `origin` (`xyz` projected onto the plane; `rpy` must
//!   be a rotation about the plane normal), `axis`.
//!
//! Joints:
//! * `revolute` and `continuous` become `rv` when the axis is parallel to the plane normal
//!   `n = u x w` (for plane XZ that is `-Y`). The dof counts the angle about `+n`: when the
//!   URDF axis points against `n`, the dof is minus the URDF joint angle (a core elementary
//!   transformation has no sign to flip).
//! * `prismatic` becomes `tv` along its in-plane direction when the axis lies in the plane
//!   (along `u` or `w` directly, otherwise between a constant rotation and its inverse).
//! * `fixed` becomes constants.
//! * `floating`, `planar` and `spherical`, or an axis out of the plane's rules, are errors
//!   that name the joint and the axis ([`urdf::UrdfImportError::NonPlanarJoint`]).
//!
//! Errors name the `[[urdf]]` entry of the model file and the URDF file's line: of the link or
//! joint at fault, of a tag that is not closed or closes another element, of a number that is
//! not one, of elements nested deeper than 64 levels (refused before the XML parser recurses).
//!
//! Ignored: `joint/limit`, `joint/dynamics` (damping, friction), `joint/mimic`,
//! `joint/calibration`, `joint/safety_controller`, `link/visual` (geometry and materials),
//! `robot/material`, collision names, the normal component of joint origins and of the centre
//! of mass (they do not change planar motion), and every component of the rotated inertia
//! tensor but the one about the plane normal.
//!
//! # Plugins
//!
//! A `kind = "plugin"` force is created by the plugin host from a dynamic library: `library`
//! with a directory separator is a path (relative to the model file); anything else is a bare
//! name (`"hysteretic_spring"` means `libhysteretic_spring.so` on Linux) searched in
//! [`LoadOptions::plugin_dirs`], the model file's directory, `MBS_PLUGIN_PATH` and next to the
//! executable. `element` names the element in the library, `params` are passed by name (every
//! parameter the element declares must be given), and the element's ports are checked against
//! `attach`. Errors name the library path and the element, parameter or symbol at fault.

pub mod compile;
pub mod error;
pub mod limits;
pub mod loaded;
pub mod overrides;
mod plugin;
pub mod provenance;
pub mod schema;
pub mod section;
pub mod source;
pub mod stage;
mod syntax;
pub mod urdf;
mod writer;

pub use compile::{load, load_str, load_with, parse_str, read_text};
pub use error::{Location, ModelError};
pub use loaded::{
    BodySummary, DofSummary, LoadOptions, LoadedModel, ModelSummary, OutputOptions, RawSection,
    RestoreError, StageSummary,
};
pub use overrides::{
    Overridden, Override, OverrideError, Refusal, apply_overrides, load_overridden, written_keys,
};
pub use provenance::{Difference, MODEL_RECORD_FILE, ModelRecord, differences};
pub use schema::{
    AdaptiveSection, Attach, Axis, BodyDampingDef, BodyDef, BodyForceDef, ChainElement, DriveDef,
    ForceDef, ForceKind, IntegratorSection, JointDef, JointSpringDamperDef, ModelFile,
    ModelSection, OutputSection, PluginDef, PointSpringDamperDef, StageDef, UrdfInclude,
};
pub use section::{
    CompiledSection, IntegratorDefaults, MainParts, SectionCompiler, SectionRegistry,
};
pub use source::{ElemPath, Source};
pub use stage::RawStage;
pub use urdf::{ImportOptions, ImportedRobot, UrdfImportError};
