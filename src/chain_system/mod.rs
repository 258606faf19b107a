//! The linear system of one linearly implicit midpoint step (imports nalgebra only: the force
//! elements add their rows to it and the implicit step solves it), `A·Δv = b`, over the free bodies'
//! twists (v, ω), lab frame, 6 per body, with every element's rate Jacobian J, damping C and
//! stiffness K, all taken at the step's predicted midpoint:
//! `A = M + Σ Jᵀ(h/2·C + h²/4·K)J`, `b = h·f_mid − Σ Jᵀ·h/2·ΔT` (ΔT: a change an element's
//! force makes over the half step whatever the velocities do, as a muscle's filtered velocity).
//! A bushing's component that damps its bodies faster than the midpoint resolves takes h·θ·C
//! in place of h/2·C ([`damping_weight`]).
//!
//! Its pattern is the chain's: a body couples to its neighbours and to the top body (the head),
//! whose muscles and ligaments reach down the spine. That part is an arrowhead (block
//! tridiagonal with a border) and is factored exactly in O(bodies). The muscles that couple two
//! non-adjacent vertebrae through their via points are kept out of the factor: their diagonal
//! blocks take the dropped pair's bound instead (a_i·a_jᵀ + a_j·a_iᵀ ≼ a_i·a_iᵀ + a_j·a_jᵀ), and
//! that factor preconditions conjugate gradients on the exact matrix. What the factor leaves out
//! (the far pairs, less their bounds) is kept in 6×6 blocks of its own, so that a product with the
//! exact matrix costs a few block products however many muscles reach far.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// The weight θ of a damping force's velocity change in the step, c·(v + θ·Δv), for a mode that
/// it damps at rate λ with h·λ/2 = `x`. The midpoint's ½ multiplies such a mode by
/// (1 − x)/(1 + x) per step, which for x > 1 is negative: a mode that physically dies within
/// the step (by e^(−2x) < 0.14) flips its sign every step instead, as the discs' shear did on the
/// 0.17 kg vertebrae at 1 ms (h·λ ≈ 8; docs/integrator.md). 1 − 1/(2x) takes the factor
/// (1 − 2(1 − θ)·x)/(1 + 2θ·x) to 0 there, and ½ stays wherever the midpoint resolves the mode.
pub fn damping_weight(x: f64) -> f64 {
    if x <= 1.0 {
        0.5
    } else {
        1.0 - 0.5 / x
    }
}

/// One body's row of a scalar element's rate Jacobian: rate = Σ rowᵀ·(v, ω).
#[derive(Debug, Clone, Copy)]
pub struct JacobianRow {
    pub body: usize,
    pub row: Vector6<f64>,
}

impl JacobianRow {
    /// The row of the rate `w · ṗ` of a body point `p` at `arm_m` from the body's CoM (lab frame):
    /// ṗ = v + ω × arm, so w·ṗ = w·v + (arm × w)·ω.
    #[inline]
    pub fn point(body: usize, arm_m: &Vector3<f64>, w: &Vector3<f64>) -> JacobianRow {
        let a = arm_m.cross(w);
        JacobianRow {
            body,
            row: Vector6::new(w.x, w.y, w.z, a.x, a.y, a.z),
        }
    }
}

/// Assembled blocks, their factor and the solution. Indexed by body; body 0 (the driven T1)
/// and held bodies are not unknowns.
#[derive(Debug, Clone)]
pub struct ChainSystem {
    /// Step (s).
    h_s: f64,
    /// Whether this step keeps the last one's matrix ([`ChainSystem::begin_reuse`]).
    reused: bool,
    /// The border (top) body.
    top: usize,
    held: Vec<bool>,
    diag: Vec<Matrix6<f64>>,
    /// `sub[i]` = A[i][i−1] for the bodies below the top.
    sub: Vec<Matrix6<f64>>,
    /// `border[j]` = A[top][j].
    border: Vec<Matrix6<f64>>,
    rhs: Vec<Vector6<f64>>,
    /// The exact matrix less the factored one, A − P, by blocks: `far[hi·n + lo]` (hi ≥ lo;
    /// the far pairs' couplings, and less their bounds on the diagonal), and the blocks in use.
    far: Vec<Matrix6<f64>>,
    far_blocks: Vec<(usize, usize)>,
    far_used: Vec<bool>,
    /// `add_scalar`'s scratch: one element's free rows and its pairs left out per row.
    active_rows: Vec<JacobianRow>,
    far_counts: Vec<usize>,
    // the factor
    inv: Vec<Matrix6<f64>>,
    lower: Vec<Matrix6<f64>>,
    border_solved: Vec<Matrix6<f64>>,
    schur_inv: Matrix6<f64>,
    // conjugate-gradient vectors
    residual: Vec<Vector6<f64>>,
    direction: Vec<Vector6<f64>>,
    product: Vec<Vector6<f64>>,
    preconditioned: Vec<Vector6<f64>>,
    /// The solution Δv per body (zero for T1 and held bodies).
    pub change: Vec<Vector6<f64>>,
    /// `correct`'s solution.
    correction: Vec<Vector6<f64>>,
}

impl ChainSystem {
    /// Make this system `src`, reusing its buffers (a new run's state without allocating). The
    /// destructuring is exhaustive: a field added and not copied here does not compile.
    pub fn copy_from(&mut self, src: &ChainSystem) {
        let ChainSystem {
            h_s,
            reused,
            top,
            held,
            diag,
            sub,
            border,
            rhs,
            far,
            far_blocks,
            far_used,
            active_rows,
            far_counts,
            inv,
            lower,
            border_solved,
            schur_inv,
            residual,
            direction,
            product,
            preconditioned,
            change,
            correction,
        } = src;
        self.h_s.clone_from(h_s);
        self.reused.clone_from(reused);
        self.top.clone_from(top);
        self.held.clone_from(held);
        self.diag.clone_from(diag);
        self.sub.clone_from(sub);
        self.border.clone_from(border);
        self.rhs.clone_from(rhs);
        self.far.clone_from(far);
        self.far_blocks.clone_from(far_blocks);
        self.far_used.clone_from(far_used);
        self.active_rows.clone_from(active_rows);
        self.far_counts.clone_from(far_counts);
        self.inv.clone_from(inv);
        self.lower.clone_from(lower);
        self.border_solved.clone_from(border_solved);
        self.schur_inv.clone_from(schur_inv);
        self.residual.clone_from(residual);
        self.direction.clone_from(direction);
        self.product.clone_from(product);
        self.preconditioned.clone_from(preconditioned);
        self.change.clone_from(change);
        self.correction.clone_from(correction);
    }

    pub fn new(n_bodies: usize) -> Self {
        let m = vec![Matrix6::zeros(); n_bodies];
        let v = vec![Vector6::zeros(); n_bodies];
        ChainSystem {
            h_s: 0.0,
            reused: false,
            top: n_bodies - 1,
            held: vec![false; n_bodies],
            diag: m.clone(),
            sub: m.clone(),
            border: m.clone(),
            rhs: v.clone(),
            far: vec![Matrix6::zeros(); n_bodies * n_bodies],
            // room for every pair, so that a step adds far blocks without allocating
            far_blocks: Vec::with_capacity(n_bodies * n_bodies),
            far_used: vec![false; n_bodies * n_bodies],
            active_rows: Vec::with_capacity(n_bodies),
            far_counts: Vec::with_capacity(n_bodies),
            inv: m.clone(),
            lower: m.clone(),
            border_solved: m,
            schur_inv: Matrix6::zeros(),
            residual: v.clone(),
            direction: v.clone(),
            product: v.clone(),
            preconditioned: v.clone(),
            correction: v.clone(),
            change: v,
        }
    }

    /// Start a step: the mass matrix on the diagonal and h·f on the right. `mass` gives each
    /// body's mass (kg), lab inertia (kg·m²) and M·a (N, N·m) at the midpoint.
    pub fn begin(
        &mut self,
        h_s: f64,
        held: &[bool],
        mass: impl Iterator<Item = (f64, Matrix3<f64>, Vector6<f64>)>,
    ) {
        self.reused = false;
        self.h_s = h_s;
        self.held.copy_from_slice(held);
        self.held[0] = true;
        for &(hi, lo) in &self.far_blocks {
            let k = hi * self.diag.len() + lo;
            self.far[k] = Matrix6::zeros();
            self.far_used[k] = false;
        }
        self.far_blocks.clear();
        for (i, (m, inertia, force)) in mass.enumerate() {
            let d = &mut self.diag[i];
            *d = Matrix6::zeros();
            if self.held[i] {
                *d = Matrix6::identity();
            } else {
                d.fixed_view_mut::<3, 3>(0, 0).fill_diagonal(m);
                d.fixed_view_mut::<3, 3>(3, 3).copy_from(&inertia);
            }
            self.set_force(i, &force);
            self.sub[i] = Matrix6::zeros();
            self.border[i] = Matrix6::zeros();
        }
    }

    /// Start a step that keeps the last step's matrix and factor: h·f on the right only.
    pub fn begin_reuse(&mut self, forces: impl Iterator<Item = Vector6<f64>>) {
        self.reused = true;
        for (i, force) in forces.enumerate() {
            self.set_force(i, &force);
        }
    }

    /// h·f on the right for body `i` (zero for T1 and held bodies).
    #[inline]
    fn set_force(&mut self, i: usize, force: &Vector6<f64>) {
        self.rhs[i] = if self.held[i] {
            Vector6::zeros()
        } else {
            force * self.h_s
        };
    }

    /// The right-hand side's part of [`ChainSystem::add_scalar`]: a change `increment` (N) that an
    /// element's tension makes over the half step whatever the velocities do.
    pub fn add_increment(&mut self, rows: &[JacobianRow], increment: f64) {
        if increment == 0.0 {
            return;
        }
        let half = 0.5 * self.h_s;
        for r in rows.iter().filter(|r| !self.held[r.body]) {
            self.rhs[r.body] -= r.row * (half * increment);
        }
    }

    /// A scalar element (ligament, facet, muscle) whose tension T acts along its rate's gradient
    /// (`rows`), with dT/d(length) = `stiffness` (N/m) and dT/d(rate) = `damping` (N·s/m), both
    /// ≥ 0, and a change `increment` (N) that T makes over the half step whatever the velocities do.
    pub fn add_scalar(
        &mut self,
        rows: &[JacobianRow],
        damping: f64,
        stiffness: f64,
        increment: f64,
    ) {
        let half = 0.5 * self.h_s;
        let e = half * (damping + half * stiffness);
        self.add_increment(rows, increment);
        if e <= 0.0 {
            return;
        }
        // the free bodies' rows, one per body (two points on one body add their rows)
        let mut active = std::mem::take(&mut self.active_rows);
        let mut far = std::mem::take(&mut self.far_counts);
        active.clear();
        for r in rows.iter().filter(|r| !self.held[r.body]) {
            match active.iter_mut().find(|a| a.body == r.body) {
                Some(a) => a.row += r.row,
                None => active.push(*r),
            }
        }
        far.clear();
        far.resize(active.len(), 0);
        for (n, ri) in active.iter().enumerate() {
            for (m, rj) in active[..n].iter().enumerate() {
                let (hi, lo) = if ri.body > rj.body {
                    (ri, rj)
                } else {
                    (rj, ri)
                };
                if self.is_coupled(ri.body, rj.body) {
                    self.block_mut(hi.body, lo.body)
                        .ger(e, &hi.row, &lo.row, 1.0);
                } else {
                    // a pair left out of the factor puts its bound on both diagonals
                    far[n] += 1;
                    far[m] += 1;
                    self.far_block_mut(hi.body, lo.body)
                        .ger(e, &hi.row, &lo.row, 1.0);
                }
            }
        }
        for (ri, &f) in active.iter().zip(&far) {
            self.diag[ri.body].ger(e * (1 + f) as f64, &ri.row, &ri.row, 1.0);
            if f > 0 {
                self.far_block_mut(ri.body, ri.body)
                    .ger(-e * f as f64, &ri.row, &ri.row, 1.0);
            }
        }
        (self.active_rows, self.far_counts) = (active, far);
    }

    /// A 6-DOF element (bushing) whose rate is Σ B_i·(v_i, ω_i) in its own frame, with diagonal
    /// damping and stiffness there. It joins adjacent bodies, or a body and the top one.
    /// `damping_rate_per_s` is each component's damping over what it moves (c·(1/m_a + 1/m_b),
    /// a rotation's over the inertias): where h times it exceeds 2, its damping takes the
    /// weight [`damping_weight`] in place of ½.
    pub fn add_block_element(
        &mut self,
        blocks: &[(usize, Matrix6<f64>)],
        damping: &Vector6<f64>,
        damping_rate_per_s: &Vector6<f64>,
        stiffness: &Vector6<f64>,
    ) {
        let half = 0.5 * self.h_s;
        let weight = damping_rate_per_s.map(|rate| damping_weight(half * rate));
        let e = (damping.component_mul(&weight) * 2.0 + stiffness * half) * half;
        for (n, (i, bi)) in blocks.iter().enumerate() {
            if self.held[*i] {
                continue;
            }
            for (m, (j, bj)) in blocks[..=n].iter().enumerate() {
                if self.held[*j] {
                    continue;
                }
                let ((hi, bhi), (lo, blo)) = if i >= j {
                    ((*i, bi), (*j, bj))
                } else {
                    ((*j, bj), (*i, bi))
                };
                assert!(
                    hi == lo || self.is_coupled(hi, lo),
                    "6-DOF elements join adjacent bodies or the top body"
                );
                // Bₕᵀ·E·Bₗ at A[hi][lo]; two entries on one body add both cross terms
                let block = bhi.transpose() * Matrix6::from_fn(|r, c| e[r] * blo[(r, c)]);
                self.add_block(hi, lo, &block);
                if hi == lo && m != n {
                    self.add_block(hi, lo, &block.transpose());
                }
            }
        }
    }

    #[inline]
    fn is_coupled(&self, i: usize, j: usize) -> bool {
        i.abs_diff(j) == 1 || i == self.top || j == self.top
    }

    /// The stored block A[hi][lo] (hi ≥ lo; its transpose is A[lo][hi]).
    #[inline]
    fn block_mut(&mut self, hi: usize, lo: usize) -> &mut Matrix6<f64> {
        if hi == lo {
            &mut self.diag[hi]
        } else if hi == self.top {
            &mut self.border[lo]
        } else {
            debug_assert_eq!(hi, lo + 1);
            &mut self.sub[hi]
        }
    }

    /// The block (hi ≥ lo) of what the factor leaves out, marked in use.
    #[inline]
    fn far_block_mut(&mut self, hi: usize, lo: usize) -> &mut Matrix6<f64> {
        let k = hi * self.diag.len() + lo;
        if !self.far_used[k] {
            self.far_used[k] = true;
            self.far_blocks.push((hi, lo));
        }
        &mut self.far[k]
    }

    #[inline]
    fn add_block(&mut self, hi: usize, lo: usize, m: &Matrix6<f64>) {
        *self.block_mut(hi, lo) += m;
    }

    /// Solve A·Δv = b into `change`, then take `refinements` conjugate-gradient iterations on
    /// the exact matrix if any far pair is coupled. Returns false if a pivot block is not
    /// positive definite (only a non-finite state makes it so).
    pub fn solve(&mut self, refinements: usize) -> bool {
        if !self.reused && !self.factor() {
            return false;
        }
        let mut x = std::mem::take(&mut self.change);
        let b = std::mem::take(&mut self.rhs);
        self.precondition(&b, &mut x);
        if !self.far_blocks.is_empty() && refinements > 0 {
            self.refine(&b, &mut x, refinements);
        }
        self.rhs = b;
        self.change = x;
        true
    }

    /// Add to `change` the solution of P·δ = `b` (per body; zero for T1 and held bodies), P the
    /// arrowhead factor of the last [`ChainSystem::solve`], without refinement: a Newton correction
    /// of the right-hand side after the solve, with that step's matrix.
    pub fn correct(&mut self, b: &[Vector6<f64>]) {
        let mut x = std::mem::take(&mut self.correction);
        self.precondition(b, &mut x);
        for (c, d) in self.change.iter_mut().zip(&x) {
            *c += d;
        }
        self.correction = x;
    }

    /// Factor the arrowhead: block Thomas elimination over the bodies below the top, then the
    /// top body's 6×6 Schur complement.
    fn factor(&mut self) -> bool {
        let top = self.top;
        for i in 1..top {
            let mut d = self.diag[i];
            let mut z = self.border[i].transpose();
            if i > 1 {
                let l = self.sub[i] * self.inv[i - 1];
                d -= l * self.sub[i].transpose();
                z -= l * self.border_solved[i - 1];
                self.lower[i] = l;
            }
            match invert_spd(&d) {
                Some(inv) => self.inv[i] = inv,
                None => return false,
            }
            self.border_solved[i] = z;
        }
        for i in (1..top).rev() {
            if i + 1 < top {
                let next = self.border_solved[i + 1];
                self.border_solved[i] -= self.sub[i + 1].transpose() * next;
            }
            self.border_solved[i] = self.inv[i] * self.border_solved[i];
        }
        let mut schur = self.diag[top];
        for j in 1..top {
            schur -= self.border[j] * self.border_solved[j];
        }
        match invert_spd(&schur) {
            Some(inv) => self.schur_inv = inv,
            None => return false,
        }
        true
    }

    /// x = P⁻¹·b with the factored arrowhead P.
    fn precondition(&self, b: &[Vector6<f64>], x: &mut [Vector6<f64>]) {
        let top = self.top;
        for i in 1..top {
            x[i] = if i > 1 {
                b[i] - self.lower[i] * x[i - 1]
            } else {
                b[i]
            };
        }
        for i in (1..top).rev() {
            if i + 1 < top {
                let next = x[i + 1];
                x[i] -= self.sub[i + 1].transpose() * next;
            }
            x[i] = self.inv[i] * x[i];
        }
        let below = 1..top;
        let r = x[below.clone()]
            .iter()
            .zip(&self.border[below.clone()])
            .fold(b[top], |r, (xj, border)| r - border * xj);
        let t = self.schur_inv * r;
        for (xj, solved) in x[below.clone()].iter_mut().zip(&self.border_solved[below]) {
            *xj -= solved * t;
        }
        x[top] = t;
        x[0] = Vector6::zeros();
    }

    /// y = A·x with the exact matrix: the arrowhead plus the left-out couplings, less their bound.
    fn apply(&self, x: &[Vector6<f64>], y: &mut [Vector6<f64>]) {
        let top = self.top;
        for i in 1..=top {
            y[i] = self.diag[i] * x[i];
        }
        for i in 2..top {
            y[i] += self.sub[i] * x[i - 1];
            y[i - 1] += self.sub[i].transpose() * x[i];
        }
        for j in 1..top {
            y[top] += self.border[j] * x[j];
            y[j] += self.border[j].transpose() * x[top];
        }
        let n = self.diag.len();
        for &(hi, lo) in &self.far_blocks {
            let f = &self.far[hi * n + lo];
            y[hi] += f * x[lo];
            if hi != lo {
                y[lo] += f.transpose() * x[hi];
            }
        }
        y[0] = Vector6::zeros();
    }

    /// Preconditioned conjugate gradients on the exact matrix, from the arrowhead's solution.
    fn refine(&mut self, b: &[Vector6<f64>], x: &mut [Vector6<f64>], refinements: usize) {
        let dot = |a: &[Vector6<f64>], b: &[Vector6<f64>]| -> f64 {
            a.iter().zip(b).map(|(u, v)| u.dot(v)).sum()
        };
        let (mut r, mut p, mut ap, mut z) = (
            std::mem::take(&mut self.residual),
            std::mem::take(&mut self.direction),
            std::mem::take(&mut self.product),
            std::mem::take(&mut self.preconditioned),
        );
        self.apply(x, &mut ap);
        for i in 0..r.len() {
            r[i] = b[i] - ap[i];
        }
        self.precondition(&r, &mut z);
        p.copy_from_slice(&z);
        let mut rz = dot(&r, &z);
        for iteration in 1..=refinements {
            if rz.is_nan() || rz <= 0.0 {
                break;
            }
            self.apply(&p, &mut ap);
            let alpha = rz / dot(&p, &ap);
            for i in 0..x.len() {
                x[i] += p[i] * alpha;
                r[i] -= ap[i] * alpha;
            }
            if iteration == refinements {
                break; // the next direction would go unused
            }
            self.precondition(&r, &mut z);
            let next = dot(&r, &z);
            let beta = next / rz;
            rz = next;
            for i in 0..p.len() {
                p[i] = z[i] + p[i] * beta;
            }
        }
        (
            self.residual,
            self.direction,
            self.product,
            self.preconditioned,
        ) = (r, p, ap, z);
    }
}

/// Inverse of a symmetric positive definite 6×6 block (Cholesky), or None.
#[inline]
fn invert_spd(m: &Matrix6<f64>) -> Option<Matrix6<f64>> {
    m.cholesky().map(|c| c.inverse())
}

#[cfg(test)]
mod tests;
