//! The linear kernel of the fit: Lawson–Hanson non-negative least squares on a weighted,
//! column-normalised design, with a Householder-QR inner solve and the SVD for dependent columns.
//!
//! $$\min_{x \ge 0} \lVert A x - b \rVert_2,\qquad A_{ij} = \sqrt{w_i}\,\varphi_{ij}/\lVert\sqrt{w}\,\varphi_{\cdot j}\rVert,
//!   \quad b_i = \sqrt{w_i}\,y_i$$
//!
//! (docs/theory.md §2.6; Lawson & Hanson, Solving Least Squares Problems, ch. 23.) Matrices are
//! row-major slices (`a[i * p + j]`, `n` rows of `p` columns). [`NnlsWork`] keeps every buffer of
//! the solve, so the IRLS loop, which solves thousands of these small systems per fit, does not
//! allocate.

use faer::Mat;

/// Relative size of a diagonal element of R below which [`NnlsWork`]'s QR hands over to the SVD.
const QR_RANK_TOL: f64 = 1e-8;

/// Lawson–Hanson non-negative least squares, `min ‖Ax − b‖, x ≥ 0` (`a` by rows; also used by
/// [`crate::drift::compare`]).
pub fn nnls(a: &[Vec<f64>], b: &[f64]) -> Vec<f64> {
    let p = a.first().map_or(0, Vec::len);
    let flat: Vec<f64> = a.iter().flatten().copied().collect();
    let mut work = NnlsWork::default();
    work.solve(&flat, a.len(), p, b).to_vec()
}

/// Rows `√w_i φ_ij` of the row-major `phi` (`p` columns), columns scaled to unit norm, into `a`;
/// the rhs `√w_i y_i` into `b` and the column norms into `norms`.
pub(super) fn weighted_design(
    phi: &[f64],
    p: usize,
    y: &[f64],
    w: &[f64],
    (a, b, norms): (&mut Vec<f64>, &mut Vec<f64>, &mut Vec<f64>),
) {
    a.clear();
    b.clear();
    norms.clear();
    for (i, &wi) in w.iter().enumerate() {
        a.extend(phi[i * p..(i + 1) * p].iter().map(|v| v * wi.sqrt()));
        b.push(y[i] * wi.sqrt());
    }
    // `Σ_i a_ij²` row by row, each in the order of `Iterator::sum` (from −0.0, i ascending).
    norms.resize(p, -0.0);
    for row in a.chunks_exact(p.max(1)) {
        for (s, v) in norms.iter_mut().zip(row) {
            *s += v * v;
        }
    }
    for s in norms.iter_mut() {
        let r = s.sqrt();
        *s = if r > 0.0 { r } else { 1.0 };
    }
    for row in a.chunks_exact_mut(p.max(1)) {
        for (v, s) in row.iter_mut().zip(norms.iter()) {
            *v /= s;
        }
    }
}

/// Least-squares solution on columns `cols` of the row-major `a` (`p` columns) and the
/// pseudoinverse (faer thin SVD).
pub(super) fn lstsq(a: &[f64], p: usize, b: &[f64], cols: &[usize]) -> (Vec<f64>, Mat<f64>) {
    let n = b.len();
    let mat = Mat::<f64>::from_fn(n, cols.len(), |i, j| a[i * p + cols[j]]);
    let pinv = match mat.thin_svd() {
        Ok(svd) => svd.pseudoinverse(),
        Err(_) => Mat::<f64>::zeros(cols.len(), n),
    };
    let x = (0..cols.len())
        .map(|j| (0..n).map(|i| pinv[(j, i)] * b[i]).sum())
        .collect();
    (x, pinv)
}

/// Lawson–Hanson's step from `x` towards the least-squares solution `s` on the passive columns
/// `cols` when `s` has a coefficient ≤ 0: the longest step that keeps every coefficient ≥ 0; the
/// coefficients it brings to (about) 0 leave the passive set.
pub(super) fn step_back(x: &mut [f64], s: &[f64], cols: &[usize], passive: &mut [bool], tol: f64) {
    let mut step = 1.0f64;
    for (k, &j) in cols.iter().enumerate() {
        if s[k] <= 0.0 {
            let d = x[j] - s[k];
            if d > 0.0 {
                step = step.min(x[j] / d);
            }
        }
    }
    for (k, &j) in cols.iter().enumerate() {
        x[j] += step * (s[k] - x[j]);
        if x[j] <= tol * 1e-3 {
            x[j] = 0.0;
            passive[j] = false;
        }
    }
}

/// The Householder reflector that maps `col` onto its first axis, in place: `col − α e₁` with
/// `α = −sign(col₀) ‖col‖`; `(α, ‖col − α e₁‖²)`, or `None` for a zero column.
pub(super) fn reflector(col: &mut [f64]) -> Option<(f64, f64)> {
    let norm = col.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm == 0.0 {
        return None;
    }
    let alpha = if col[0] > 0.0 { -norm } else { norm };
    col[0] -= alpha;
    Some((alpha, col.iter().map(|v| v * v).sum::<f64>()))
}

/// Apply the Householder reflection `I − 2 v vᵀ/‖v‖²` to `x` (`‖v‖² = vnorm2`; none when 0).
pub(super) fn reflect(v: &[f64], vnorm2: f64, x: &mut [f64]) {
    if vnorm2 == 0.0 {
        return;
    }
    let f = 2.0 * v.iter().zip(&*x).map(|(x, y)| x * y).sum::<f64>() / vnorm2;
    for (o, x) in x.iter_mut().zip(v) {
        *o -= f * x;
    }
}

/// Smallest Cholesky pivot of the normalised Gram matrix (`R_kk²` of the QR of the normalised
/// columns) the normal-equations solve accepts; below it [`GramNnls::solve`] declines and the
/// QR ([`NnlsWork`]) decides. The solution error of the normal equations is about
/// `ε · cond(A)²`; with every pivot above 1e-6 it stays near `ε · p / 1e-6 ≈ 1e-9` relative.
const GRAM_PIVOT_TOL: f64 = 1e-6;

/// Lawson–Hanson NNLS on the normal equations of the weighted, column-normalised design:
///
/// $$\min_{x\ge 0}\ \tfrac12 x^\top G x - h^\top x,\qquad G = A^\top A,\quad h = A^\top b$$
///
/// (`A`, `b` as in [`weighted_design`]). Its gradient `h − G x` is `Aᵀ(b − A x)`, so the steps,
/// the tolerance and the solution are those of [`NnlsWork::solve`]; building `G` and `h` costs
/// `n p (p + 1)/2` and everything after it depends on `p` alone, where the QR form pays
/// `O(n p)` at every step. The passive set of the previous solve is the starting guess (the IRLS
/// solves a sequence of nearly equal problems); the solution does not depend on it — with `G`
/// positive definite the NNLS minimum is unique — only the number of steps does.
#[derive(Debug, Default, Clone)]
pub(super) struct GramNnls {
    /// `G`, row-major `p × p`.
    g: Vec<f64>,
    h: Vec<f64>,
    /// Column norms `‖√w φ_·j‖` (1 for a zero column).
    pub(super) norms: Vec<f64>,
    bnorm2: f64,
    passive: Vec<bool>,
    /// The solution of the last [`Self::solve`].
    pub(super) x: Vec<f64>,
    z: Vec<f64>,
    grad: Vec<f64>,
    cols: Vec<usize>,
    /// Cholesky factor of `G` on `cols`, row-major `k × k` (lower triangle).
    l: Vec<f64>,
}

/// `Σ_i w_i φ_ij φ_ik` (lower triangle of `g`, row-major `p × p`), `Σ_i w_i φ_ij y_i` into `h`;
/// returns `Σ_i w_i y_i²`. `P` columns known at compile time: the per-point loops unroll.
fn accumulate<const P: usize>(
    phi: &[f64],
    y: &[f64],
    w: &[f64],
    g: &mut [f64],
    h: &mut [f64],
) -> f64 {
    let mut gl = [[0.0f64; P]; P];
    let mut hl = [0.0f64; P];
    let mut bnorm2 = 0.0;
    for (row, (&wi, &yi)) in phi.chunks_exact(P).zip(w.iter().zip(y)) {
        let row: &[f64; P] = row.try_into().expect("rows of P columns");
        bnorm2 += wi * yi * yi;
        for j in 0..P {
            let wj = wi * row[j];
            hl[j] += wj * yi;
            for k in 0..=j {
                gl[j][k] += wj * row[k];
            }
        }
    }
    for j in 0..P {
        h[j] = hl[j];
        g[j * P..=j * P + j].copy_from_slice(&gl[j][..=j]);
    }
    bnorm2
}

/// [`accumulate`] for any number of columns.
fn accumulate_any(
    phi: &[f64],
    p: usize,
    y: &[f64],
    w: &[f64],
    g: &mut [f64],
    h: &mut [f64],
) -> f64 {
    let mut bnorm2 = 0.0;
    for (row, (&wi, &yi)) in phi.chunks_exact(p.max(1)).zip(w.iter().zip(y)) {
        bnorm2 += wi * yi * yi;
        for (j, (&rj, hj)) in row.iter().zip(h.iter_mut()).enumerate() {
            let wj = wi * rj;
            *hj += wj * yi;
            for (gk, &rk) in g[j * p..=j * p + j].iter_mut().zip(row) {
                *gk += wj * rk;
            }
        }
    }
    bnorm2
}

impl GramNnls {
    /// `G`, `h` and the column norms of the design `√w_i φ_ij / ‖·‖` with rhs `√w_i y_i`.
    pub(super) fn build(&mut self, phi: &[f64], p: usize, y: &[f64], w: &[f64]) {
        self.g.clear();
        self.g.resize(p * p, 0.0);
        self.h.clear();
        self.h.resize(p, 0.0);
        let (g, h) = (&mut self.g[..], &mut self.h[..]);
        self.bnorm2 = match p {
            1 => accumulate::<1>(phi, y, w, g, h),
            2 => accumulate::<2>(phi, y, w, g, h),
            3 => accumulate::<3>(phi, y, w, g, h),
            4 => accumulate::<4>(phi, y, w, g, h),
            5 => accumulate::<5>(phi, y, w, g, h),
            6 => accumulate::<6>(phi, y, w, g, h),
            7 => accumulate::<7>(phi, y, w, g, h),
            8 => accumulate::<8>(phi, y, w, g, h),
            _ => accumulate_any(phi, p, y, w, g, h),
        };
        self.norms.clear();
        self.norms.extend((0..p).map(|j| {
            let r = self.g[j * p + j].sqrt();
            if r > 0.0 { r } else { 1.0 }
        }));
        for j in 0..p {
            self.h[j] /= self.norms[j];
            for k in 0..=j {
                let v = self.g[j * p + k] / (self.norms[j] * self.norms[k]);
                self.g[j * p + k] = v;
                self.g[k * p + j] = v;
            }
        }
    }

    /// Solve into [`Self::x`] (normalised coordinates: divide by [`Self::norms`]); `false` when
    /// a passive set is too close to dependent for the normal equations or the steps do not
    /// settle (the caller then solves by QR).
    pub(super) fn solve(&mut self, n: usize, p: usize) -> bool {
        if self.passive.len() != p {
            self.passive.clear();
            self.passive.resize(p, false);
        }
        self.x.clear();
        self.x.resize(p, 0.0);
        let tol = 1e-12 * self.bnorm2.sqrt().max(f64::MIN_POSITIVE) * (n.max(p) as f64);
        // The previous passive set, less the columns its least squares puts at ≤ 0.
        for _ in 0..=p {
            self.cols.clear();
            self.cols.extend((0..p).filter(|&j| self.passive[j]));
            if self.cols.is_empty() {
                break;
            }
            if !self.cholesky_solve(p) {
                return false;
            }
            if self.z.iter().all(|&v| v > 0.0) {
                for (k, &j) in self.cols.iter().enumerate() {
                    self.x[j] = self.z[k];
                }
                break;
            }
            for (k, &j) in self.cols.iter().enumerate() {
                if self.z[k] <= 0.0 {
                    self.passive[j] = false;
                }
            }
        }
        for _outer in 0..(3 * p + 3) {
            self.grad.clear();
            self.grad.extend(
                (0..p).map(|j| {
                    self.h[j] - (0..p).map(|k| self.g[j * p + k] * self.x[k]).sum::<f64>()
                }),
            );
            let g = &self.grad;
            let Some(jmax) = (0..p)
                .filter(|&j| !self.passive[j])
                .max_by(|&u, &v| g[u].total_cmp(&g[v]))
            else {
                return true;
            };
            if g[jmax] <= tol {
                return true;
            }
            self.passive[jmax] = true;
            let mut settled = false;
            for _inner in 0..(3 * p + 3) {
                self.cols.clear();
                self.cols.extend((0..p).filter(|&j| self.passive[j]));
                if !self.cholesky_solve(p) {
                    return false;
                }
                if self.z.iter().all(|&v| v > 0.0) {
                    for (k, &j) in self.cols.iter().enumerate() {
                        self.x[j] = self.z[k];
                    }
                    settled = true;
                    break;
                }
                step_back(&mut self.x, &self.z, &self.cols, &mut self.passive, tol);
                if !self.passive.iter().any(|&q| q) {
                    settled = true;
                    break;
                }
            }
            if !settled {
                return false;
            }
        }
        false
    }

    /// `G_cc z = h_c` by Cholesky into `z`; `false` when a pivot is ≤ [`GRAM_PIVOT_TOL`].
    fn cholesky_solve(&mut self, p: usize) -> bool {
        let k = self.cols.len();
        self.l.clear();
        self.l.resize(k * k, 0.0);
        for r in 0..k {
            for c in 0..=r {
                let mut v = self.g[self.cols[r] * p + self.cols[c]];
                for m in 0..c {
                    v -= self.l[r * k + m] * self.l[c * k + m];
                }
                if r == c {
                    if v <= GRAM_PIVOT_TOL {
                        return false;
                    }
                    self.l[r * k + r] = v.sqrt();
                } else {
                    self.l[r * k + c] = v / self.l[c * k + c];
                }
            }
        }
        self.z.clear();
        self.z.extend(self.cols.iter().map(|&j| self.h[j]));
        for r in 0..k {
            let s: f64 = (0..r).map(|m| self.l[r * k + m] * self.z[m]).sum();
            self.z[r] = (self.z[r] - s) / self.l[r * k + r];
        }
        for r in (0..k).rev() {
            let s: f64 = (r + 1..k).map(|m| self.l[m * k + r] * self.z[m]).sum();
            self.z[r] = (self.z[r] - s) / self.l[r * k + r];
        }
        true
    }
}

/// The buffers of one NNLS solve, reused from one solve to the next.
#[derive(Debug, Default, Clone)]
pub(super) struct NnlsWork {
    x: Vec<f64>,
    passive: Vec<bool>,
    resid: Vec<f64>,
    grad: Vec<f64>,
    cols: Vec<usize>,
    /// The passive columns, column-major, reduced in place to R (above the diagonal) and the
    /// Householder vectors (on and below it).
    q: Vec<f64>,
    /// The rhs, reduced in place to `Qᵀb`.
    qtb: Vec<f64>,
    /// `R_cc` (the reflectors' α).
    diag: Vec<f64>,
    /// `‖v_c‖²` of each reflector (0: the column needed none).
    vnorm2: Vec<f64>,
    /// The columns `q` holds, and how many of their reflectors are complete.
    qr_cols: Vec<usize>,
    qr_done: usize,
    sol: Vec<f64>,
}

impl NnlsWork {
    /// Lawson–Hanson NNLS of the row-major `a` (`n × p`) and `b`; the solution, `p` values.
    pub(super) fn solve(&mut self, a: &[f64], n: usize, p: usize, b: &[f64]) -> &[f64] {
        self.x.clear();
        self.x.resize(p, 0.0);
        self.passive.clear();
        self.passive.resize(p, false);
        self.qr_cols.clear();
        self.qr_done = 0;
        let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
        let tol = 1e-12 * bnorm.max(f64::MIN_POSITIVE) * (n.max(p) as f64);
        for _outer in 0..(3 * p + 3) {
            self.gradient(a, n, p, b);
            let g = &self.grad;
            let Some(jmax) = (0..p)
                .filter(|&j| !self.passive[j])
                .max_by(|&u, &v| g[u].total_cmp(&g[v]))
            else {
                break;
            };
            if g[jmax] <= tol {
                break;
            }
            self.passive[jmax] = true;
            for _inner in 0..(3 * p + 3) {
                self.cols.clear();
                self.cols.extend((0..p).filter(|&j| self.passive[j]));
                if !self.qr_solve(a, n, p, b) {
                    self.sol = lstsq(a, p, b, &self.cols).0;
                }
                let (x, s, cols) = (&mut self.x, &self.sol, &self.cols);
                if s.iter().all(|&v| v > 0.0) {
                    for (k, &j) in cols.iter().enumerate() {
                        x[j] = s[k];
                    }
                    break;
                }
                step_back(x, s, cols, &mut self.passive, tol);
                if !self.passive.iter().any(|&q| q) {
                    break;
                }
            }
        }
        &self.x
    }

    /// `Aᵀ(b − A x)` into `grad`.
    fn gradient(&mut self, a: &[f64], n: usize, p: usize, b: &[f64]) {
        let x = &self.x;
        self.resid.clear();
        self.resid
            .extend((0..n).map(|i| b[i] - (0..p).map(|j| a[i * p + j] * x[j]).sum::<f64>()));
        // `Σ_i a_ij r_i` for every j at once, row by row: each sum in the order of `Iterator::sum`
        // (from −0.0, i ascending), so the same value, with the p sums interleaved.
        self.grad.clear();
        self.grad.resize(p, -0.0);
        for (row, r) in a.chunks_exact(p.max(1)).zip(&self.resid) {
            for (g, v) in self.grad.iter_mut().zip(row) {
                *g += v * r;
            }
        }
    }

    /// Least-squares solution on the columns `cols` of `a` into `sol` by Householder QR (Golub &
    /// Van Loan, Matrix Computations, section 5.3.3), `O(n k²)`: it matches the SVD's
    /// pseudo-inverse ([`lstsq`]) to rounding on a full-rank system. `false` when a column is
    /// (near-)dependent on the others (`|R_kk| ≤ 1e-8 max|R_jj|`): the minimum-norm solution of
    /// the SVD is then the one wanted.
    ///
    /// Column `c` of the reduction depends only on columns `0..=c`, and each later column takes
    /// the reflectors in order: the reflectors of the longest prefix `cols` shares with the last
    /// solve of this NNLS (a column added after the others, the usual case) are kept, and only
    /// the new columns are reduced, with the same operations in the same order as from scratch.
    fn qr_solve(&mut self, a: &[f64], n: usize, p: usize, b: &[f64]) -> bool {
        let k = self.cols.len();
        if k == 0 || n < k {
            return false;
        }
        let keep = (self.qr_cols.iter().zip(&self.cols))
            .take_while(|(u, v)| u == v)
            .count()
            .min(self.qr_done);
        self.q.truncate(keep * n);
        self.diag.truncate(keep);
        self.vnorm2.truncate(keep);
        for &j in &self.cols[keep..] {
            let start = self.q.len();
            self.q.extend((0..n).map(|i| a[i * p + j]));
            let (done, new) = self.q.split_at_mut(start);
            for c in 0..keep {
                reflect(&done[c * n + c..(c + 1) * n], self.vnorm2[c], &mut new[c..]);
            }
        }
        self.qtb.clear();
        self.qtb.extend_from_slice(b);
        for c in 0..keep {
            reflect(
                &self.q[c * n + c..(c + 1) * n],
                self.vnorm2[c],
                &mut self.qtb[c..],
            );
        }
        self.qr_cols.clone_from(&self.cols);
        self.qr_done = keep;
        for c in keep..k {
            let (done, rest) = self.q.split_at_mut((c + 1) * n);
            let col = &mut done[c * n..];
            let Some((alpha, vnorm2)) = reflector(&mut col[c..]) else {
                return false;
            };
            self.diag.push(alpha);
            self.vnorm2.push(vnorm2);
            let v = &col[c..];
            for other in rest.chunks_exact_mut(n) {
                reflect(v, vnorm2, &mut other[c..]);
            }
            reflect(v, vnorm2, &mut self.qtb[c..]);
            self.qr_done = c + 1;
        }
        let dmax = self.diag.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        if self.diag.iter().any(|d| d.abs() <= QR_RANK_TOL * dmax) {
            return false;
        }
        // Back substitution R x = Qᵀb (R above the diagonal is stored in q, its diagonal in diag).
        self.sol.clear();
        self.sol.resize(k, 0.0);
        for r in (0..k).rev() {
            let s: f64 = (r + 1..k).map(|c| self.q[c * n + r] * self.sol[c]).sum();
            self.sol[r] = (self.qtb[r] - s) / self.diag[r];
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::fit::reference;
    use crate::model::terms::TermKind;
    use crate::test_util::log_taus;

    /// 30 τ and the shapes of the five linear terms there (row-major).
    fn linear_shapes() -> (Vec<f64>, Vec<f64>) {
        let tau = log_taus(0.01, 100.0, 30);
        let kinds = [
            TermKind::Quantization,
            TermKind::White,
            TermKind::Flicker,
            TermKind::Rrw,
            TermKind::Ramp,
        ];
        let phi: Vec<f64> = tau
            .iter()
            .flat_map(|&t| kinds.iter().map(move |k| k.shape(t, 0.0, 0.0)))
            .collect();
        (tau, phi)
    }

    /// The weighted, normalised design of the five linear terms on 30 τ (row-major), and its rhs.
    fn design() -> (Vec<f64>, Vec<f64>) {
        let (tau, phi) = linear_shapes();
        let y: Vec<f64> = tau.iter().map(|t| 1e-6 / t + 1e-9 * t).collect();
        let w: Vec<f64> = y.iter().map(|v| 1.0 / (v * v)).collect();
        let (mut a, mut b, mut norms) = (Vec::new(), Vec::new(), Vec::new());
        weighted_design(&phi, 5, &y, &w, (&mut a, &mut b, &mut norms));
        (a, b)
    }

    fn rows(a: &[f64], p: usize) -> Vec<Vec<f64>> {
        a.chunks(p).map(<[f64]>::to_vec).collect()
    }

    #[test]
    fn qr_least_squares_matches_the_svd_and_hands_dependent_columns_over() {
        let (a, b) = design();
        let mut w = NnlsWork::default();
        for cols in [vec![1], vec![1, 3], vec![0, 1, 2, 3, 4], vec![2, 4]] {
            w.cols = cols.clone();
            assert!(w.qr_solve(&a, b.len(), 5, &b));
            let (svd, _) = lstsq(&a, 5, &b, &cols);
            // Agreement to rounding relative to the solution's size (coefficients the data put
            // at ~0 come out as ±1e-15 from either method).
            let scale = svd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (f, s) in w.sol.iter().zip(&svd) {
                assert!(
                    (f - s).abs() <= 1e-9 * scale,
                    "{cols:?}: {:?} vs {svd:?}",
                    w.sol
                );
            }
        }
        // A repeated column is dependent: the QR declines, the SVD's minimum-norm answer is used.
        let dup: Vec<f64> = a.chunks(5).flat_map(|r| [r[1], r[1]]).collect();
        w.cols = vec![0, 1];
        assert!(!w.qr_solve(&dup, b.len(), 2, &b));
    }

    #[test]
    fn the_reused_buffers_give_the_straightforward_solution_bit_for_bit() {
        let (a, b) = design();
        let mut w = NnlsWork::default();
        // Every subset of columns (a dependent pair among them), one workspace for all of them,
        // against the allocating reference.
        for mask in 1u32..32 {
            let cols: Vec<usize> = (0..5).filter(|j| mask & (1 << j) != 0).collect();
            let mut sub: Vec<f64> = a
                .chunks(5)
                .flat_map(|r| cols.iter().map(|&j| r[j]))
                .collect();
            let k = cols.len();
            if k >= 2 {
                for r in sub.chunks_mut(k) {
                    r[k - 1] = r[0]; // a repeated column: the SVD path
                }
            }
            for rhs in [b.clone(), b.iter().map(|v| -v).collect()] {
                let fast = w.solve(&sub, rhs.len(), k, &rhs).to_vec();
                let slow = reference::nnls(&rows(&sub, k), &rhs);
                assert_eq!(fast, slow, "{cols:?}");
                assert_eq!(nnls(&rows(&sub, k), &rhs), slow);
            }
        }
    }

    #[test]
    fn the_normal_equations_give_the_qr_solution_and_decline_dependent_columns() {
        let (tau, phi) = linear_shapes();
        let mut gram = GramNnls::default();
        let mut qr = NnlsWork::default();
        let mut n_solved = 0;
        // Data that put some terms at 0 and some not, weighted several ways; one workspace for
        // all of them (the passive set of each solve starts the next).
        for (yi, y) in [
            tau.iter()
                .map(|t| 1e-6 / t + 1e-9 * t)
                .collect::<Vec<f64>>(),
            tau.iter()
                .map(|t| 1e-6 / t - 1e-8 + 3e-10 * t * t)
                .collect(),
            tau.iter()
                .map(|t| 2e-4 / (t * t) + 1e-6 / t + 1e-7)
                .collect(),
        ]
        .iter()
        .enumerate()
        {
            for wpow in [2.0, 1.0, 0.0] {
                let w: Vec<f64> = y.iter().map(|v| 1.0 / v.abs().powf(wpow)).collect();
                let (mut a, mut b, mut norms) = (Vec::new(), Vec::new(), Vec::new());
                weighted_design(&phi, 5, y, &w, (&mut a, &mut b, &mut norms));
                let want: Vec<f64> = qr
                    .solve(&a, b.len(), 5, &b)
                    .iter()
                    .zip(&norms)
                    .map(|(x, s)| x / s)
                    .collect();
                gram.build(&phi, 5, y, &w);
                if !gram.solve(b.len(), 5) {
                    continue; // declined: the caller uses the QR
                }
                n_solved += 1;
                let got: Vec<f64> = gram.x.iter().zip(&gram.norms).map(|(x, s)| x / s).collect();
                let scale = want
                    .iter()
                    .zip(&norms)
                    .fold(0.0f64, |m, (v, s)| m.max((v * s).abs()));
                for ((g, q), s) in got.iter().zip(&want).zip(&norms) {
                    assert!(
                        ((g - q) * s).abs() <= 1e-8 * scale,
                        "data {yi}, w ∝ y^-{wpow}: {got:?} vs {want:?}"
                    );
                }
            }
        }
        assert!(n_solved >= 6, "the normal equations solved {n_solved} of 9");
        // A repeated column (G singular) and one 1e-4 away from it: the pivot check declines both
        // passive sets; the pair without a repeat is solved.
        let y: Vec<f64> = tau.iter().map(|t| 1e-6 / t + 1e-9 * t).collect();
        let w: Vec<f64> = y.iter().map(|v| 1.0 / (v * v)).collect();
        let near: Vec<f64> = phi
            .chunks(5)
            .zip(&tau)
            .flat_map(|(r, t)| [r[1], r[1], r[1] * (1.0 + 1e-4 * t.ln()), r[3]])
            .collect();
        let mut fresh = GramNnls::default();
        fresh.build(&near, 4, &y, &w);
        for (cols, ok) in [(vec![0, 1], false), (vec![0, 2], false), (vec![0, 3], true)] {
            fresh.cols = cols.clone();
            assert_eq!(fresh.cholesky_solve(4), ok, "{cols:?}");
        }
    }
}
