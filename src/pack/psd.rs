//! Particle-size distributions (PSD): their check, the radii they give (makeCloud's
//! deterministic quantiles) and the fractions a set of radii achieves.
//!
//! Plain data and arithmetic: nothing here places or moves a sphere.

use super::GenerateError;
use serde::{Deserialize, Serialize};

/// A particle-size distribution: diameters and cumulative passing fractions (non-decreasing,
/// from 0 to 1), piecewise linear, by mass or by number.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Psd {
    pub sizes: Vec<f64>,
    pub cumulative: Vec<f64>,
    /// True: `cumulative` is by mass (Yade's `distributeMass=True`); false: by number.
    pub by_mass: bool,
}

impl Default for Psd {
    /// The seed paper's Table 1 as Yade's drainage example writes it: by mass 35 % d = 0.6,
    /// 35 % d = 0.85, 30 % d = 1.0–1.4.
    fn default() -> Self {
        Psd {
            sizes: vec![0.599, 0.6, 0.849, 0.85, 1.0, 1.40],
            cumulative: vec![0.0, 0.35, 0.35, 0.70, 0.70, 1.0],
            by_mass: true,
        }
    }
}

impl Psd {
    /// Check sizes and fractions.
    pub fn validate(&self) -> Result<(), GenerateError> {
        let (s, c) = (&self.sizes, &self.cumulative);
        if s.len() != c.len() || s.len() < 2 {
            return Err(GenerateError::InvalidPsd(format!(
                "{} sizes and {} fractions; need the same number, at least 2",
                s.len(),
                c.len()
            )));
        }
        if c[0] != 0.0 || c[c.len() - 1] != 1.0 {
            return Err(GenerateError::InvalidPsd(
                "cumulative fractions must start at 0 and end at 1".into(),
            ));
        }
        for k in 0..s.len() {
            if s[k].is_nan() || s[k] <= 0.0 || !s[k].is_finite() {
                return Err(GenerateError::InvalidPsd(format!(
                    "size {} must be > 0",
                    s[k]
                )));
            }
            if k > 0 && (s[k] < s[k - 1] || c[k] < c[k - 1]) {
                return Err(GenerateError::InvalidPsd(format!(
                    "sizes and fractions must be non-decreasing (item {k})"
                )));
            }
        }
        Ok(())
    }

    /// Cumulative number distribution at the PSD's sizes (unnormalised): by mass, a piece of
    /// mass fraction Δc spread uniformly over diameters [a, b] holds a number
    /// ∝ Δc/(b − a) · (a⁻² − b⁻²) (Yade's `psdCumm2`); a zero-width piece ∝ 2Δc/a³.
    fn cumulative_number(&self) -> Vec<f64> {
        let (s, c) = (&self.sizes, &self.cumulative);
        let mut out = vec![0.0; s.len()];
        for k in 1..s.len() {
            let dc = c[k] - c[k - 1];
            let piece = if !self.by_mass {
                dc
            } else if s[k] > s[k - 1] {
                dc / (s[k] - s[k - 1]) * (s[k - 1].powi(-2) - s[k].powi(-2))
            } else {
                2.0 * dc / s[k].powi(3)
            };
            out[k] = out[k - 1] + piece;
        }
        let total = out[s.len() - 1];
        out.iter().map(|x| x / total).collect()
    }

    /// `n` radii, largest first: makeCloud's deterministic quantiles
    /// `u_i = (n − i + ½)/(n + 1)` of the number distribution.
    pub fn radii(&self, n: usize) -> Vec<f64> {
        let cum = self.cumulative_number();
        let half: Vec<f64> = self.sizes.iter().map(|d| 0.5 * d).collect();
        (0..n)
            .map(|i| {
                let u = (n as f64 - i as f64 + 0.5) / (n as f64 + 1.0);
                let (piece, t) = psd_piece(u, &cum);
                let (a, b) = (half[piece], half[piece + 1]);
                if self.by_mass {
                    // inverse of the cumulative number within the piece (Yade's pow3Interp)
                    (t * (b.powi(-2) - a.powi(-2)) + a.powi(-2)).powf(-0.5)
                } else {
                    a + t * (b - a)
                }
            })
            .collect()
    }

    /// The pieces with a non-zero share, as (d_min, d_max, target fraction).
    pub fn classes(&self) -> Vec<(f64, f64, f64)> {
        (1..self.sizes.len())
            .filter(|&k| self.cumulative[k] > self.cumulative[k - 1])
            .map(|k| {
                (
                    self.sizes[k - 1],
                    self.sizes[k],
                    self.cumulative[k] - self.cumulative[k - 1],
                )
            })
            .collect()
    }
}

/// Yade's `psdGetPiece`: the piece `k` with `cum[k] ≤ u < cum[k+1]`, and the position in it.
fn psd_piece(u: f64, cum: &[f64]) -> (usize, f64) {
    let sz = cum.len();
    let mut i = 0;
    while i < sz && cum[i] <= u {
        i += 1;
    }
    if i == sz {
        return (sz - 2, 1.0);
    }
    let k = i - 1;
    (k, (u - cum[k]) / (cum[k + 1] - cum[k]))
}

/// One PSD class of a generated packing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PsdClass {
    pub d_min: f64,
    pub d_max: f64,
    pub target_fraction: f64,
    pub achieved_fraction: f64,
    pub count: usize,
}

/// Achieved fractions (by mass or number, as the PSD) of each class of `psd`; a sphere belongs
/// to the first class whose diameter range (with a 1e-9 relative margin) contains it.
pub fn psd_fractions(psd: &Psd, radii: &[f64]) -> Vec<PsdClass> {
    let classes = psd.classes();
    let mut amount = vec![0.0; classes.len()];
    let mut count = vec![0usize; classes.len()];
    let mut total = 0.0;
    for &r in radii {
        let d = 2.0 * r;
        let w = if psd.by_mass { d * d * d } else { 1.0 };
        total += w;
        if let Some(k) = classes
            .iter()
            .position(|&(lo, hi, _)| d >= lo * (1.0 - 1e-9) && d <= hi * (1.0 + 1e-9))
        {
            amount[k] += w;
            count[k] += 1;
        }
    }
    classes
        .iter()
        .enumerate()
        .map(|(k, &(lo, hi, f))| PsdClass {
            d_min: lo,
            d_max: hi,
            target_fraction: f,
            achieved_fraction: amount[k] / total,
            count: count[k],
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn radii_follow_the_psd_by_mass() {
        let psd = Psd::default();
        for n in [1000, 5000, 40000] {
            let r = psd.radii(n);
            assert_eq!(r.len(), n);
            assert!(r.windows(2).all(|w| w[0] >= w[1]), "largest first");
            for c in psd_fractions(&psd, &r) {
                assert!(
                    (c.achieved_fraction - c.target_fraction).abs() < 0.02,
                    "n={n}: class {}–{}: {} vs {}",
                    c.d_min,
                    c.d_max,
                    c.achieved_fraction,
                    c.target_fraction
                );
            }
            let counted: usize = psd_fractions(&psd, &r).iter().map(|c| c.count).sum();
            assert_eq!(counted, n, "every sphere is in a class");
        }
    }

    #[test]
    fn by_number_psd_is_linear_in_the_quantile() {
        let psd = Psd {
            sizes: vec![1.0, 2.0],
            cumulative: vec![0.0, 1.0],
            by_mass: false,
        };
        let r = psd.radii(3);
        // u = 3.5/4, 2.5/4, 1.5/4 → d = 1 + u
        assert_relative_eq!(r[0], 0.5 * (1.0 + 3.5 / 4.0), max_relative = 1e-15);
        assert_relative_eq!(r[2], 0.5 * (1.0 + 1.5 / 4.0), max_relative = 1e-15);
    }

    #[test]
    fn invalid_psd_is_rejected() {
        let bad = Psd {
            sizes: vec![1.0, 0.5],
            cumulative: vec![0.0, 1.0],
            by_mass: true,
        };
        assert!(bad.validate().is_err());
        let bad = Psd {
            sizes: vec![1.0, 2.0],
            cumulative: vec![0.1, 1.0],
            by_mass: true,
        };
        assert!(bad.validate().is_err());
    }
}
