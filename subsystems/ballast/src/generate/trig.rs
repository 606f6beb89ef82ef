//! A portable sine and cosine, so that the shapes' bits are the same on every machine.

// sine and cosine from + - * only, so the bits are the same on every machine: argument
// reduction by pi/2 in two parts (Cody & Waite) and the fdlibm minimax kernels on [-pi/4, pi/4]
// (Sun Microsystems, fdlibm k_sin.c / k_cos.c, 1993); accurate to about 1 ulp for |x| < 1e5
#[allow(clippy::excessive_precision)] // the constants as published, rounded by the compiler
pub(super) fn sin_cos(x: f64) -> (f64, f64) {
    const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
    // first 33 bits of pi/2 and the rest
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let k = (x * FRAC_2_PI).round();
    let r = (x - k * PIO2_1) - k * PIO2_1T;
    let z = r * r;
    let s = r + z * r * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    let c =
        w + (((1.0 - w) - hz) + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6))))));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mbs_core::Rng;

    #[test]
    fn portable_sin_cos_matches_the_platform_to_an_ulp_or_two() {
        let mut rng = Rng::new(3);
        for _ in 0..100_000 {
            let x = rng.range(-20.0, 20.0);
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() <= 4.0 * f64::EPSILON, "sin({x})");
            assert!((c - x.cos()).abs() <= 4.0 * f64::EPSILON, "cos({x})");
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }
}
