//! The LAMMPS deck of a disk pile: a data file with the scene's own grains (positions, sizes,
//! masses) and an input script with the same box, gravity, friction and, for the mean pair,
//! the same contact frequency and damping ratio.
//!
//! How the two contact laws are matched (docs/benchmarks.md, "The peer"):
//! * Ballast gives a pair of effective mass `m` the stiffness `c = m k_c^2` and the damping
//!   `2 beta m k_c`. LAMMPS's `gran/hooke/history` has one stiffness `K_n` for all pairs and
//!   the damping `m gamma_n`: `gamma_n = 2 beta k_c` matches the damping of every pair, and
//!   `K_n = (m_mean / 2) k_c^2` the frequency of a pair of two grains of the mean mass. A wall
//!   contact's effective mass is the grain's own, so the walls get `K_n = m_mean k_c^2`.
//! * The tangential stiffness and damping are `K_t = r_c K_n` and `gamma_t = r_d gamma_n` with
//!   Ballast's stick ratios `r_c`, `r_d` (1 by default; LAMMPS's own default is `K_t = 2/7 K_n`).
//! * LAMMPS makes a sphere's mass from its density, `4/3 pi r^3 rho`: each atom's density is
//!   chosen so that its mass is the disk's, `rho pi r^2 t`. `fix nve/sphere disc` gives the
//!   disk's moment of inertia `m r^2 / 2`.

use mbs_ballast::Ballast;
use mbs_ballast::config::BallastParams;
use mbs_ballast::shape::ShapeKind;
use std::fmt::Write;

/// The constants LAMMPS is given, derived from the scene's (SI units).
#[derive(Clone, Debug, PartialEq)]
pub struct MatchedLaw {
    /// Normal stiffness of a particle pair (N/m).
    pub kn: f64,
    /// Normal stiffness of a particle–wall contact (N/m).
    pub kn_wall: f64,
    /// Tangential stiffness ratio `K_t / K_n`.
    pub kt_ratio: f64,
    /// Normal damping rate `gamma_n` (1/s).
    pub gamma_n: f64,
    /// Tangential damping rate `gamma_t` (1/s).
    pub gamma_t: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
}

/// Why a scene has no LAMMPS deck.
#[derive(Debug, thiserror::Error)]
pub enum DeckError {
    /// A grain is not a disk.
    #[error(
        "grain {0} is a polygon: LAMMPS's granular pair styles are for spheres, so the peer runs the pile-disks scenes only"
    )]
    NotADisk(usize),
    /// The particle contacts are not given by a contact frequency and damping ratio.
    #[error("the particle contacts have no contact frequency (k_c): the peer matches frequencies")]
    NoFrequency,
    /// The scene has no hard box.
    #[error("the scene has no hard box")]
    NoBox,
}

/// The matched constants of the medium's particle contacts.
pub fn matched_law(b: &Ballast) -> Result<MatchedLaw, DeckError> {
    let pair = &b.params().contact.particle;
    let k_c = pair.k_c().ok_or(DeckError::NoFrequency)?;
    let beta = pair.damping_ratio.unwrap_or(0.0);
    let m_mean = b.masses().iter().sum::<f64>() / b.len().max(1) as f64;
    let gamma_n = 2.0 * beta * k_c;
    Ok(MatchedLaw {
        kn: 0.5 * m_mean * k_c * k_c,
        kn_wall: m_mean * k_c * k_c,
        kt_ratio: pair.stick_stiffness_ratio.unwrap_or(1.0),
        gamma_n,
        gamma_t: gamma_n * pair.stick_damping_ratio.unwrap_or(1.0),
        friction: pair.friction,
    })
}

/// The interior of the scene's box: `(x_lo, x_hi, y_hi)` (m); the bottom is at `y = 0`.
pub fn interior(params: &BallastParams) -> Result<(f64, f64, f64), DeckError> {
    let bx = params.box_.as_ref().ok_or(DeckError::NoBox)?;
    Ok((
        bx.shift - 0.5 * bx.width,
        bx.shift + 0.5 * bx.width,
        bx.height,
    ))
}

/// The data file: every grain of the medium at `q` (its coordinates, `3 n`, m and rad), as a
/// sphere of the disk's diameter whose density gives it the disk's mass.
pub fn data_file(b: &Ballast, q: &[f64], name: &str) -> Result<String, DeckError> {
    let (x_lo, x_hi, y_hi) = interior(b.params())?;
    let mut out = String::new();
    let _ = writeln!(out, "LAMMPS data file of {name}, written by ballast\n");
    let _ = writeln!(out, "{} atoms\n1 atom types\n", b.len());
    let _ = writeln!(out, "{x_lo:.17e} {x_hi:.17e} xlo xhi");
    let _ = writeln!(out, "0 {y_hi:.17e} ylo yhi");
    let _ = writeln!(out, "-0.5 0.5 zlo zhi\n");
    let _ = writeln!(out, "Atoms # sphere\n");
    for (i, (shape, &mass)) in b.shapes().iter().zip(b.masses()).enumerate() {
        if shape.kind != ShapeKind::Disk {
            return Err(DeckError::NotADisk(i));
        }
        let r = shape.radius;
        let density = mass / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
        let _ = writeln!(
            out,
            "{} 1 {:.17e} {:.17e} {:.17e} {:.17e} 0",
            i + 1,
            2.0 * r,
            density,
            q[3 * i],
            q[3 * i + 1]
        );
    }
    Ok(out)
}

/// The input script: the data file `data`, the matched law, gravity `g` (m/s^2, downwards),
/// `steps` steps of `dt` (s), velocity Verlet on disks, then the final positions to
/// `final.dump`, to the bit (LAMMPS's default `%g` keeps six digits, 1 um on a pile 0.1 m
/// high: as much as a contact's overlap, so that a count of touching pairs from the dumped
/// positions missed or added contacts).
pub fn input_script(
    b: &Ballast,
    law: &MatchedLaw,
    g: f64,
    dt: f64,
    steps: u64,
) -> Result<String, DeckError> {
    let (x_lo, x_hi, _) = interior(b.params())?;
    let MatchedLaw {
        kn,
        kn_wall,
        kt_ratio,
        gamma_n,
        gamma_t,
        friction,
    } = law;
    let (kt, kt_wall) = (kt_ratio * kn, kt_ratio * kn_wall);
    // the skin: a tenth of the smallest diameter, rebuilt when a grain moved half of it
    let d_min = b
        .shapes()
        .iter()
        .map(|s| 2.0 * s.radius)
        .fold(f64::INFINITY, f64::min);
    let skin = 0.1 * d_min;
    let thermo = (steps / 20).max(1);
    Ok(format!(
        "# written by ballast bench --peer lammps\n\
         units si\n\
         dimension 2\n\
         atom_style sphere\n\
         boundary f fm p\n\
         newton off\n\
         comm_modify vel yes\n\
         read_data data.lammps\n\
         variable total_mass equal mass(all)\n\
         print \"total mass ${{total_mass}}\"\n\
         neighbor {skin:.6e} bin\n\
         neigh_modify delay 0 every 1 check yes\n\
         pair_style gran/hooke/history {kn:.17e} {kt:.17e} {gamma_n:.17e} {gamma_t:.17e} {friction:.17e} 1\n\
         pair_coeff * *\n\
         fix side_walls all wall/gran hooke/history {kn_wall:.17e} {kt_wall:.17e} {gamma_n:.17e} {gamma_t:.17e} {friction:.17e} 1 xplane {x_lo:.17e} {x_hi:.17e}\n\
         fix floor all wall/gran hooke/history {kn_wall:.17e} {kt_wall:.17e} {gamma_n:.17e} {gamma_t:.17e} {friction:.17e} 1 yplane 0.0 NULL\n\
         fix gravity all gravity {g:.17e} vector 0 -1 0\n\
         fix integrate all nve/sphere disc\n\
         fix plane all enforce2d\n\
         compute contacts all contact/atom\n\
         compute contact_sum all reduce sum c_contacts\n\
         thermo_style custom step time atoms ke c_contact_sum\n\
         thermo_modify norm no\n\
         thermo {thermo}\n\
         timestep {dt:.17e}\n\
         run {steps}\n\
         write_dump all custom final.dump id x y vx vy modify sort id format float %.17g\n"
    ))
}
