//! Joint 95% intervals of several fitted parameters by the Laplace approximation: the
//! log-likelihood's Hessian at the estimate by central differences on the search scale, its
//! negative inverse as the covariance, and `ẑ ± 1.96 σ` per parameter (decision 0025). The
//! intervals then account for how the parameters trade off, which intervals with the others
//! held at their estimates do not.

use crate::error::SimError;

/// The 97.5% quantile of the standard normal.
pub const Z_975: f64 = 1.959_963_984_540_054;

/// Intervals `(lo, hi)` on the search scale around `z` (where the log-likelihood is `f0`),
/// from `f` evaluated with steps `h`; `None` if the Hessian is not negative definite there.
pub fn laplace_intervals(
    f: &mut dyn FnMut(&[f64]) -> Result<f64, SimError>,
    z: &[f64],
    h: &[f64],
    f0: f64,
) -> Result<Option<Vec<(f64, f64)>>, SimError> {
    let p = z.len();
    let mut at = |moves: &[(usize, f64)]| -> Result<f64, SimError> {
        let mut point = z.to_vec();
        for &(i, d) in moves {
            point[i] += d;
        }
        f(&point)
    };
    // A = −H, the observed information.
    let mut a = vec![vec![0.0; p]; p];
    for i in 0..p {
        let (plus, minus) = (at(&[(i, h[i])])?, at(&[(i, -h[i])])?);
        a[i][i] = -(plus - 2.0 * f0 + minus) / (h[i] * h[i]);
        for j in 0..i {
            let pp = at(&[(i, h[i]), (j, h[j])])?;
            let pm = at(&[(i, h[i]), (j, -h[j])])?;
            let mp = at(&[(i, -h[i]), (j, h[j])])?;
            let mm = at(&[(i, -h[i]), (j, -h[j])])?;
            let v = -(pp - pm - mp + mm) / (4.0 * h[i] * h[j]);
            a[i][j] = v;
            a[j][i] = v;
        }
    }
    let Some(variances) = inverse_diagonal(&a) else { return Ok(None) };
    Ok(Some(z.iter().zip(variances).map(|(&zi, v)| (zi - Z_975 * v.sqrt(), zi + Z_975 * v.sqrt())).collect()))
}

/// The diagonal of `a⁻¹` for a symmetric positive-definite `a` (Cholesky); `None` otherwise.
fn inverse_diagonal(a: &[Vec<f64>]) -> Option<Vec<f64>> {
    let p = a.len();
    let mut l = vec![vec![0.0; p]; p];
    for i in 0..p {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if !(d > 0.0 && d.is_finite()) {
                    return None;
                }
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    // (a⁻¹)_jj = ‖L⁻¹ e_j‖²: solve L y = e_j.
    let diagonal = (0..p)
        .map(|j| {
            let mut y = vec![0.0; p];
            for i in j..p {
                let s: f64 = (j..i).map(|k| l[i][k] * y[k]).sum();
                y[i] = (if i == j { 1.0 } else { 0.0 } - s) / l[i][i];
            }
            y.iter().map(|v| v * v).sum()
        })
        .collect();
    Some(diagonal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quadratic_log_likelihood_gives_the_intervals_of_its_inverse_information() {
        // ln L = −½ zᵀ A z with A = [[2, 1.2], [1.2, 1]]: A⁻¹ = [[1, −1.2], [−1.2, 2]] / 0.56.
        let a = [[2.0, 1.2], [1.2, 1.0]];
        let mut f = |z: &[f64]| -> Result<f64, SimError> {
            Ok(-0.5 * (0..2).map(|i| (0..2).map(|j| z[i] * a[i][j] * z[j]).sum::<f64>()).sum::<f64>())
        };
        let ci = laplace_intervals(&mut f, &[0.0, 0.0], &[0.3, 0.2], 0.0).unwrap().unwrap();
        let (s0, s1) = ((1.0f64 / 0.56).sqrt(), (2.0f64 / 0.56).sqrt());
        assert!((ci[0].1 - Z_975 * s0).abs() < 1e-9 && (ci[0].0 + Z_975 * s0).abs() < 1e-9, "{ci:?}");
        assert!((ci[1].1 - Z_975 * s1).abs() < 1e-9, "{ci:?}");
        // Held at the other's estimate, the first interval would be only ±1.96/√2.
        assert!(ci[0].1 > Z_975 / 2f64.sqrt() * 1.5);
        // A saddle has no Laplace intervals.
        let mut saddle = |z: &[f64]| -> Result<f64, SimError> { Ok(z[0] * z[0] - z[1] * z[1]) };
        assert_eq!(laplace_intervals(&mut saddle, &[0.0, 0.0], &[0.1, 0.1], 0.0).unwrap(), None);
    }
}
