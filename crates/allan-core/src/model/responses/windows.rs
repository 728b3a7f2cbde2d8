//! The expectations of the window statistics: MTOTVAR/TTOTVAR, HTOTVAR and Theo1 (TheoH's
//! long-τ part) for a term's phase covariance `K` (docs/theory.md §18.12).
//!
//! **Totals.** Each `3m`-point window `w` (phase for MTOT, rate for HTOT) is detrended by the
//! half-means slope and extended by even reflection to `w*` (9m points), and
//! `I = Σ_{j<6m} z_j²` with `z_j = Σ_{t<m} (w*_{j+t} − 2w*_{j+m+t} + w*_{j+2m+t})` ([`crate::adev::totals`]).
//! Every `z_j` is a fixed linear combination `a_j · w` of the window: with `π(i)` the window index
//! of extended point `i` and `g_j` the ±1/−2 weights of the three m-blocks,
//! `a_j = u_j − c_j β`, where `u_j(k) = Σ_{π(i)=k} g_j(i)` (at most six intervals of constant
//! weight in `k`), `c_j = Σ_i g_j(i) π(i)` and `β` the slope's weights (`∓1/(h₁h₂)` on the first and
//! last `⌊3m/2⌋` points). `a_j` annihilates a constant and a linear trend, so for every window
//! position `E[z_j²] = Σ_{k,l} a_j(k) a_j(l) K(k − l)` exactly, independent of the record length.
//! With `a_j` a list of intervals `I_p` with weights `w_p`, that is `Σ_{p,q} w_p w_q B(I_p, I_q)`,
//! `B` the sum of `K` over a rectangle of lags, `O(1)` from the second cumulative sums of `K`:
//! `O(m)` per τ in all (6m values of `j`).
//!
//! * MTOTVAR `= E[Σ_j z_j²] / (12 m³ τ²)` (phase windows, `z_j` of m-point sums);
//! * HTOTVAR `= E[Σ_j z_j²] / (36 m³)` on rate windows: a rate interval `[k₀, k₁)` sums to
//!   `(θ_{k₁} − θ_{k₀})/τ₀`, so `a_j` becomes point weights on `3m + 1` phase points;
//! * TTOTVAR `= τ²/3 · MTOTVAR`.
//!
//! **Theo1** (*SP 1065* eq. 30, `m` even, `h = m/2`): every `(i, δ)` term is the four-point
//! combination `θ₀ − θ_{h−δ} + θ_m − θ_{h+δ}`, so
//! `E[Theo1] = Σ_{δ<h} E[(θ₀ − θ_{h−δ} + θ_m − θ_{h+δ})²]/(h − δ) / (0.75 m² τ₀²)`, also independent
//! of the record length.
//!
//! The ramp's phase `t²/2` is deterministic: its statistic is `Σ_j (a_j · k²τ₀²/2)²` (HTOTVAR of a
//! ramp is 0: the detrend removes its linear rate exactly).

use crate::sum::Neumaier;

/// `K` at the integer lags `0 …= n` (even in the lag).
pub(super) struct Lags(Vec<f64>);

impl Lags {
    pub(super) fn new(n: usize, k: impl Fn(i64) -> f64) -> Self {
        Self((0..=n as i64).map(k).collect())
    }

    /// The kernel's values at lags `0, 1, …` as they are.
    pub(super) fn from_values(k: Vec<f64>) -> Self {
        Self(k)
    }

    fn at(&self, d: i64) -> f64 {
        self.0[d.unsigned_abs() as usize]
    }
}

/// `P(x) = Σ_{0≤e<x} K(e)` and `Q(y) = Σ_{0≤x<y} P(x)` (negative arguments: minus the sums over
/// `[x, 0)`), for `|x| ≤ n + 2`, so that a rectangle of lags sums in `O(1)`. Both tables are
/// compensated running sums ([`Neumaier`]): their rounding stays relative to each entry, not
/// to the largest.
struct Blocks {
    p: Vec<f64>,
    q: Vec<f64>,
    off: i64,
}

impl Blocks {
    fn new(k: &Lags, n: i64) -> Self {
        let off = n + 2;
        let len = (2 * off + 1) as usize;
        let mut p = vec![0.0; len];
        let mut q = vec![0.0; len];
        let mut acc = Neumaier::new();
        for x in 0..off {
            acc.add(k.at(x));
            p[(x + 1 + off) as usize] = acc.value();
        }
        let mut acc = Neumaier::new();
        for x in (-off + 1..0).rev() {
            acc.add(-k.at(x));
            p[(x + off) as usize] = acc.value();
        }
        let mut acc = Neumaier::new();
        for y in 0..off {
            acc.add(p[(y + off) as usize]);
            q[(y + 1 + off) as usize] = acc.value();
        }
        let mut acc = Neumaier::new();
        for y in (-off + 1..0).rev() {
            acc.add(-p[(y + off) as usize]);
            q[(y + off) as usize] = acc.value();
        }
        Self { p, q, off }
    }

    fn q(&self, y: i64) -> f64 {
        self.q[(y + self.off) as usize]
    }

    /// `Σ_{k∈[k0,k1)} Σ_{l∈[l0,l1)} K(k − l)`.
    fn block(&self, (k0, k1): (i64, i64), (l0, l1): (i64, i64)) -> f64 {
        debug_assert!(self.p.len() == self.q.len());
        (self.q(k1 - l0 + 1) - self.q(k0 - l0 + 1)) - (self.q(k1 - l1 + 1) - self.q(k0 - l1 + 1))
    }
}

/// An interval `[k0, k1)` of window indices with a weight.
type Piece = (i64, i64, f64);

/// `a_j` of the window statistic (module docs) as weighted intervals of the `3m` window indices.
fn combination(m: i64, j: i64, out: &mut Vec<Piece>) {
    out.clear();
    let n3 = 3 * m;
    let mut c = 0.0;
    for (b, w) in [(0, 1.0), (1, -2.0), (2, 1.0)] {
        let (i0, i1) = (j + b * m, j + (b + 1) * m);
        for s in 0..3i64 {
            let (a, e) = (i0.max(s * n3), i1.min((s + 1) * n3));
            if a >= e {
                continue;
            }
            let (k0, k1) = match s {
                0 => (n3 - e, n3 - a),
                1 => (a - n3, e - n3),
                _ => (3 * n3 - e, 3 * n3 - a),
            };
            c += w * ((k0 + k1 - 1) * (k1 - k0)) as f64 / 2.0;
            out.push((k0, k1, w));
        }
    }
    let (h1, h2) = (n3 / 2, (n3 + 1) / 2);
    let slope = c / (h1 * h2) as f64;
    out.push((0, h1, slope));
    out.push((h2, h2 + h1, -slope));
}

/// `E[Σ_j z_j²]` of phase windows (MTOT), the `z_j` of m-point sums.
pub(super) fn mtot_sum(k: &Lags, m: usize) -> f64 {
    let mi = m as i64;
    let blocks = Blocks::new(k, 3 * mi);
    let mut a = Vec::with_capacity(8);
    let mut total = Neumaier::new();
    for j in 0..6 * mi {
        combination(mi, j, &mut a);
        let mut e = 0.0;
        for (p, &(k0, k1, wp)) in a.iter().enumerate() {
            e += wp * wp * blocks.block((k0, k1), (k0, k1));
            for &(l0, l1, wq) in &a[p + 1..] {
                e += 2.0 * wp * wq * blocks.block((k0, k1), (l0, l1));
            }
        }
        total.add(e);
    }
    total.value()
}

/// `E[Σ_j z_j²]·τ₀²` of rate windows (HTOT): each rate interval `[k0, k1)` of weight `w` is `+w`
/// at phase point `k1` and `−w` at `k0`.
pub(super) fn htot_sum(k: &Lags, m: usize) -> f64 {
    let mi = m as i64;
    let mut a = Vec::with_capacity(8);
    let mut pts: Vec<(i64, f64)> = Vec::with_capacity(16);
    let mut total = Neumaier::new();
    for j in 0..6 * mi {
        combination(mi, j, &mut a);
        pts.clear();
        for &(k0, k1, w) in &a {
            pts.push((k1, w));
            pts.push((k0, -w));
        }
        total.add(quad(&pts, k));
    }
    total.value()
}

/// `Σ_{p,q} w_p w_q K(t_p − t_q)` of point weights.
fn quad(pts: &[(i64, f64)], k: &Lags) -> f64 {
    let mut e = 0.0;
    for (p, &(tp, wp)) in pts.iter().enumerate() {
        e += wp * wp * k.at(0);
        for &(tq, wq) in &pts[p + 1..] {
            e += 2.0 * wp * wq * k.at(tp - tq);
        }
    }
    e
}

/// `Σ_{δ<h} E[(θ₀ − θ_{h−δ} + θ_m − θ_{h+δ})²]/(h − δ)` for even `m = 2h`.
pub(super) fn theo1_sum(k: &Lags, m: usize) -> f64 {
    let (mi, h) = (m as i64, (m / 2) as i64);
    let mut total = Neumaier::new();
    for d in 0..h {
        let pts = [(0, 1.0), (h - d, -1.0), (mi, 1.0), (h + d, -1.0)];
        total.add(quad(&pts, k) / (h - d) as f64);
    }
    total.value()
}

/// The ramp's (unit R, τ₀ = 1) `Σ_j (a_j · k²/2)²` of phase windows (MTOT).
pub(super) fn mtot_ramp(m: usize) -> f64 {
    let mi = m as i64;
    // Σ_{k∈[k0,k1)} k² = S(k1) − S(k0), S(n) = (n−1)n(2n−1)/6
    let s = |n: i64| {
        let n = n as f64;
        (n - 1.0) * n * (2.0 * n - 1.0) / 6.0
    };
    let mut a = Vec::with_capacity(8);
    let mut total = Neumaier::new();
    for j in 0..6 * mi {
        combination(mi, j, &mut a);
        let z: f64 = a.iter().map(|&(k0, k1, w)| w * (s(k1) - s(k0)) / 2.0).sum();
        total.add(z * z);
    }
    total.value()
}

/// The ramp's (unit R, τ₀ = 1) Theo1 sum: the four-point combination of `t²/2` is `h² − δ²`.
pub(super) fn theo1_ramp(m: usize) -> f64 {
    let h = (m / 2) as f64;
    (0..m / 2)
        .map(|d| {
            let d = d as f64;
            (h * h - d * d).powi(2) / (h - d)
        })
        .sum()
}

/// The literal detrend-and-reflect map of a `3m`-sample window (the definition of
/// [`crate::adev::totals`]) as a dense `6m × 3m` matrix: row `j` holds the weights of the `z_j`
/// second difference on the window's samples, column `c` is the map applied to the unit vector
/// `e_c`. The direct reference the interval form [`combination`] and the MTOT responses are
/// tested against.
#[cfg(test)]
pub(crate) fn literal_map(m: usize) -> Vec<Vec<f64>> {
    let n3 = 3 * m;
    let mut rows = vec![vec![0.0; n3]; 6 * m];
    for c in 0..n3 {
        let mut w = vec![0.0; n3];
        w[c] = 1.0;
        let (h1, h2) = (n3 / 2, n3.div_ceil(2));
        let s1: f64 = w[..h1].iter().sum();
        let s2: f64 = w[h2..h2 + h1].iter().sum();
        let slope = (s2 - s1) / (h1 * h2) as f64;
        let w0: Vec<f64> = (0..n3).map(|k| w[k] - slope * k as f64).collect();
        let mut ext: Vec<f64> = w0.iter().rev().copied().collect();
        ext.extend(&w0);
        ext.extend(w0.iter().rev());
        for (j, row) in rows.iter_mut().enumerate() {
            let blk = |b: usize| ext[j + b * m..j + (b + 1) * m].iter().sum::<f64>();
            row[c] = blk(0) - 2.0 * blk(1) + blk(2);
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interval form of `a_j` equals the literal detrend-and-reflect map applied to unit
    /// vectors (the definition of [`crate::adev::totals`]), for m odd and even.
    #[test]
    fn combination_equals_the_literal_map() {
        for m in [1usize, 2, 3, 4, 7] {
            let n3 = 3 * m;
            // column c of the map: the z_j of the window e_c
            let lit = literal_map(m);
            let mut a = Vec::new();
            for (j, row) in lit.iter().enumerate() {
                combination(m as i64, j as i64, &mut a);
                let mut dense = vec![0.0; n3];
                for &(k0, k1, w) in &a {
                    for d in dense.iter_mut().take(k1 as usize).skip(k0 as usize) {
                        *d += w;
                    }
                }
                for (x, y) in dense.iter().zip(row) {
                    assert!(
                        (x - y).abs() < 1e-12,
                        "m = {m}, j = {j}: {dense:?} vs {row:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn block_sums_equal_the_double_sums() {
        let k = Lags::new(40, |d| {
            let t = d.unsigned_abs() as f64;
            t * t * t / 12.0 - 0.5 * t + if d == 0 { 1.0 } else { 0.0 }
        });
        let b = Blocks::new(&k, 30);
        for (i, j) in [
            ((0, 5), (0, 5)),
            ((3, 17), (10, 30)),
            ((20, 30), (0, 1)),
            ((4, 4), (1, 9)),
        ] {
            let want: f64 = (i.0..i.1)
                .flat_map(|x| (j.0..j.1).map(move |y| (x, y)))
                .map(|(x, y)| k.at(x - y))
                .sum();
            assert!(
                (b.block(i, j) - want).abs() <= 1e-9 * want.abs().max(1.0),
                "{i:?} {j:?}"
            );
        }
    }
}
