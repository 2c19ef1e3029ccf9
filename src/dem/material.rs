//! Materials and contact physics: Yade's `FrictMat` and `Ip2_FrictMat_FrictMat_FrictPhys`.

use serde::{Deserialize, Serialize};

/// A frictional elastic material, as Yade's `FrictMat`.
///
/// `poisson` is **not** Poisson's ratio: Yade uses it as the ratio of shear to normal contact
/// stiffness of one body (`ks_i = poisson · young · r_i`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictMat {
    /// Young's modulus E (Pa); a body's normal contact stiffness is `E · r`.
    pub young: f64,
    /// Shear-to-normal stiffness ratio (Yade's `poisson`).
    pub poisson: f64,
    /// Inter-particle friction angle φ (radians).
    pub friction_angle: f64,
    /// Mass density (kg/m³).
    pub density: f64,
}

impl Default for FrictMat {
    /// The spheres of Yade's drainage example: E = 1.5e8 Pa, ks/kn = 0.4, φ = 30°, ρ = 2600.
    fn default() -> Self {
        FrictMat {
            young: 15e7,
            poisson: 0.4,
            friction_angle: 30f64.to_radians(),
            density: 2600.0,
        }
    }
}

impl FrictMat {
    /// The frictionless wall material of Yade's drainage example (E = 1.5e8, ks/kn = 0.4, φ = 0,
    /// ρ = 0).
    pub fn frictionless_wall() -> Self {
        FrictMat {
            friction_angle: 0.0,
            density: 0.0,
            ..FrictMat::default()
        }
    }
}

/// Stiffnesses and friction of one contact, fixed when the contact is created (Yade's
/// `FrictPhys`: `kn`, `ks`, `tangensOfFrictionAngle`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactPhysics {
    pub kn: f64,
    pub ks: f64,
    pub tan_phi: f64,
}

/// `Ip2_FrictMat_FrictMat_FrictPhys`: `kn = 2·E1r1·E2r2 / (E1r1 + E2r2)`, `ks` the same
/// combination of `E_i r_i ν_i`, `tan φ` of the smaller friction angle.
///
/// `r1`, `r2` are the contact's reference radii: the two sphere radii for a sphere–sphere
/// contact, the sphere radius twice for a sphere–wall contact (`Ig2_Box_Sphere_ScGeom` sets
/// `radius1 = radius2 = sphere radius`). A non-positive radius takes the other's value, as Yade.
pub fn contact_physics(m1: &FrictMat, r1: f64, m2: &FrictMat, r2: f64) -> ContactPhysics {
    let ra = if r1 > 0.0 { r1 } else { r2 };
    let rb = if r2 > 0.0 { r2 } else { r1 };
    let kna = m1.young * ra;
    let knb = m2.young * rb;
    let ksa = kna * m1.poisson;
    let ksb = knb * m2.poisson;
    ContactPhysics {
        kn: 2.0 * kna * knb / (kna + knb),
        ks: 2.0 * ksa * ksb / (ksa + ksb),
        tan_phi: m1.friction_angle.min(m2.friction_angle).tan(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn equal_materials_give_harmonic_radius_stiffness() {
        let m = FrictMat::default();
        let p = contact_physics(&m, 0.3, &m, 0.7);
        let expected = 2.0 * m.young * 0.3 * 0.7 / (0.3 + 0.7);
        assert_relative_eq!(p.kn, expected, max_relative = 1e-15);
        assert_relative_eq!(p.ks, 0.4 * expected, max_relative = 1e-15);
        assert_relative_eq!(p.tan_phi, 30f64.to_radians().tan(), max_relative = 1e-15);
    }

    #[test]
    fn sphere_wall_uses_sphere_radius_and_smaller_friction() {
        let s = FrictMat::default();
        let w = FrictMat::frictionless_wall();
        let p = contact_physics(&w, 0.5, &s, 0.5);
        assert_relative_eq!(p.kn, s.young * 0.5, max_relative = 1e-15);
        assert_eq!(p.tan_phi, 0.0);
    }

    #[test]
    fn different_moduli_combine_harmonically() {
        let a = FrictMat {
            young: 1e8,
            poisson: 0.5,
            ..FrictMat::default()
        };
        let b = FrictMat {
            young: 3e8,
            poisson: 0.2,
            friction_angle: 0.1,
            ..FrictMat::default()
        };
        let p = contact_physics(&a, 1.0, &b, 2.0);
        let (ka, kb) = (1e8, 6e8);
        assert_relative_eq!(p.kn, 2.0 * ka * kb / (ka + kb), max_relative = 1e-15);
        let (sa, sb) = (0.5 * ka, 0.2 * kb);
        assert_relative_eq!(p.ks, 2.0 * sa * sb / (sa + sb), max_relative = 1e-15);
        assert_relative_eq!(p.tan_phi, 0.1f64.tan(), max_relative = 1e-15);
    }
}
