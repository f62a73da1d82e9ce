//! Numerical conventions shared by every layer (MODEL.md §0).
//!
//! Every A, B, C and D gets `P0` added before normalisation, and every logarithm is taken as
//! `ln(x + LN_EPS)`. Several decisions of the reference hinge on the resulting −16-nat penalties,
//! so these constants are not tunable.

/// `p0 = exp(-16)`, added to every raw likelihood, transition, preference and prior entry.
pub const P0: f64 = 1.125_351_747_192_591_e-7;
/// Added inside every logarithm.
pub const LN_EPS: f64 = 1e-16;

/// `ln(x + 1e-16)`.
#[inline]
pub fn ln_eps(x: f64) -> f64 {
    (x + LN_EPS).ln()
}

/// `(x + p0) / Σ (x + p0)`, summed in index order like the reference.
pub fn normalise_with_p0(raw: &[f64]) -> Vec<f64> {
    let z: f64 = raw.iter().map(|v| v + P0).sum();
    raw.iter().map(|v| (v + P0) / z).collect()
}

/// `exp(v - max v) / Σ exp(v - max v)`; empty in, empty out.
pub fn softmax(v: &[f64]) -> Vec<f64> {
    let mut out = v.to_vec();
    softmax_in_place(&mut out);
    out
}

/// In-place variant of [`softmax`].
pub fn softmax_in_place(v: &mut [f64]) {
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !max.is_finite() {
        return;
    }
    let mut z = 0.0;
    for x in v.iter_mut() {
        *x = (*x - max).exp();
        z += *x;
    }
    for x in v.iter_mut() {
        *x /= z;
    }
}

/// The index of the first largest value (0 for an empty slice).
pub fn argmax(v: &[f64]) -> usize {
    v.iter().enumerate().fold(0, |best, (i, &x)| if x > v[best] { i } else { best })
}

/// The reference's categorical draw: the first index `i` with `r < Σ_{j≤i} p_j`, or `None`
/// when the cumulative mass never exceeds `r` (e.g. an all-zero vector).
pub fn first_index_below_cumsum(p: &[f64], r: f64) -> Option<usize> {
    let mut acc = 0.0;
    for (i, &pi) in p.iter().enumerate() {
        acc += pi;
        if r < acc {
            return Some(i);
        }
    }
    None
}

/// Shannon entropy in bits, with `0 log 0 = 0`.
pub fn entropy_bits(p: &[f64]) -> f64 {
    -p.iter().filter(|&&x| x > 0.0).map(|&x| x * x.log2()).sum::<f64>()
}

/// `KL(p ‖ q) = Σ p ln(p / q)` in nats, with `0 ln 0 = 0` (MODEL.md M4); infinite when `q`
/// lacks mass that `p` has.
pub fn kl_divergence(p: &[f64], q: &[f64]) -> f64 {
    p.iter().zip(q).filter(|(&a, _)| a > 0.0).map(|(&a, &b)| a * (a / b).ln()).sum()
}

/// Dot product over the common length, with four independent accumulators so the additions
/// pipeline and vectorise (the order differs from a left fold only by rounding).
#[inline]
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// `out[i] = dot(&rows[i * n..(i + 1) * n], x)` with `n = x.len()`, bit for bit, four rows at
/// a time (each row keeps [`dot`]'s order; the rows only share the loads of `x`).
pub fn dot_rows(rows: &[f64], x: &[f64], out: &mut [f64]) {
    let n = x.len();
    let row = |i: usize| &rows[i * n..(i + 1) * n];
    let quads = out.len() / 4;
    let head = n / 4 * 4;
    for q in 0..quads {
        let r: [&[f64]; 4] = [row(4 * q), row(4 * q + 1), row(4 * q + 2), row(4 * q + 3)];
        let mut acc = [[0.0; 4]; 4];
        let chunks = x[..head]
            .chunks_exact(4)
            .zip(r[0][..head].chunks_exact(4))
            .zip(r[1][..head].chunks_exact(4))
            .zip(r[2][..head].chunks_exact(4))
            .zip(r[3][..head].chunks_exact(4));
        for ((((xs, y0), y1), y2), y3) in chunks {
            for k in 0..4 {
                acc[0][k] += y0[k] * xs[k];
                acc[1][k] += y1[k] * xs[k];
                acc[2][k] += y2[k] * xs[k];
                acc[3][k] += y3[k] * xs[k];
            }
        }
        for (j, (a, rj)) in acc.iter().zip(&r).enumerate() {
            let tail: f64 = rj[head..].iter().zip(&x[head..]).map(|(y, x)| y * x).sum();
            out[4 * q + j] = (a[0] + a[1]) + (a[2] + a[3]) + tail;
        }
    }
    for (i, o) in out.iter_mut().enumerate().skip(4 * quads) {
        *o = dot(row(i), x);
    }
}

/// Sum with four independent accumulators (see [`dot`]).
#[inline]
pub fn sum(a: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let chunks = a.chunks_exact(4);
    let tail: f64 = chunks.remainder().iter().sum();
    for x in chunks {
        for k in 0..4 {
            acc[k] += x[k];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p0_is_exp_minus_16() {
        assert!((P0 - (-16f64).exp()).abs() < 1e-22);
    }

    #[test]
    fn categorical_draw_follows_the_reference_rule() {
        let p = [0.2, 0.0, 0.5, 0.3];
        assert_eq!(first_index_below_cumsum(&p, 0.0), Some(0));
        assert_eq!(first_index_below_cumsum(&p, 0.2), Some(2));
        assert_eq!(first_index_below_cumsum(&p, 0.99), Some(3));
        assert_eq!(first_index_below_cumsum(&[0.0; 3], 0.5), None);
    }

    #[test]
    fn dot_rows_equals_dot_bit_for_bit() {
        // Lengths around the chunk of four, row counts around the block of four.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.3
        };
        for n in [0, 1, 3, 4, 5, 21] {
            for m in [0, 1, 3, 4, 7, 84] {
                let rows: Vec<f64> = (0..m * n).map(|_| next()).collect();
                let x: Vec<f64> = (0..n).map(|_| next() * 1e-3).collect();
                let mut out = vec![f64::NAN; m];
                dot_rows(&rows, &x, &mut out);
                for (i, o) in out.iter().enumerate() {
                    assert_eq!(o.to_bits(), dot(&rows[i * n..(i + 1) * n], &x).to_bits(), "n {n} m {m} row {i}");
                }
            }
        }
    }

    #[test]
    fn kl_of_identical_is_zero_and_entropy_of_fair_coin_is_one_bit() {
        assert_eq!(kl_divergence(&[0.5, 0.5], &[0.5, 0.5]), 0.0);
        assert!((entropy_bits(&[0.5, 0.5]) - 1.0).abs() < 1e-15);
        assert!((entropy_bits(&[0.7, 0.3]) - 0.881_290_899).abs() < 1e-9);
    }
}
