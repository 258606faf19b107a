//! The chain system against dense linear algebra.

use super::*;
use nalgebra::{DMatrix, DVector};

#[test]
fn a_damped_mode_never_flips_sign_and_the_midpoint_stays_where_it_resolves_the_mode() {
    // the step's factor on a mode damped at rate λ, x = h·λ/2: (1 − 2(1 − θ)·x)/(1 + 2θ·x)
    let factor = |x: f64| {
        let theta = damping_weight(x);
        (1.0 - 2.0 * (1.0 - theta) * x) / (1.0 + 2.0 * theta * x)
    };
    for n in 0..=10_000 {
        let x = 1e-3 * n as f64 * n as f64 / 100.0; // 0 to 1000, dense near 0
        let f = factor(x);
        assert!((-1e-12..=1.0).contains(&f), "factor {f} at x = {x}");
        if x <= 1.0 {
            assert_eq!(damping_weight(x), 0.5, "the midpoint rule at x = {x}");
        } else {
            assert!(
                f.abs() < 1e-12,
                "factor {f} at x = {x}: the mode dies within the step"
            );
        }
    }
    // continuous where the rule changes: no jump in the matrix as a step's x crosses 1
    assert!((damping_weight(1.0 + 1e-9) - 0.5).abs() < 1e-8);
}

fn system(n: usize) -> ChainSystem {
    let mut s = ChainSystem::new(n);
    let mass = (0..n).map(|i| {
        let m = 0.4 + 0.1 * i as f64;
        (
            m,
            Matrix3::identity() * 5e-4,
            Vector6::from_fn(|r, _| (i + r) as f64 - 3.0),
        )
    });
    s.begin(1e-3, &vec![false; n], mass);
    s
}

fn row(body: usize, seed: f64) -> JacobianRow {
    JacobianRow {
        body,
        row: Vector6::from_fn(|r, _| (seed + r as f64 * 1.3).cos()),
    }
}

/// The exact matrix as a dense one, column by column through `apply`.
fn dense(s: &ChainSystem) -> DMatrix<f64> {
    let n = s.diag.len() - 1;
    let mut a = DMatrix::zeros(6 * n, 6 * n);
    let mut x = vec![Vector6::zeros(); n + 1];
    let mut y = x.clone();
    for c in 0..6 * n {
        x.iter_mut().for_each(|v| *v = Vector6::zeros());
        x[1 + c / 6][c % 6] = 1.0;
        s.apply(&x, &mut y);
        for r in 0..6 * n {
            a[(r, c)] = y[1 + r / 6][r % 6];
        }
    }
    a
}

/// The largest error of `solve` against a dense LU solve of the exact matrix, relative to
/// the largest component of the solution, and that of the arrowhead factor's solve alone.
fn errors_against_dense(mut s: ChainSystem) -> (f64, f64) {
    let n = s.diag.len() - 1;
    let a = dense(&s);
    let b: Vec<f64> = (1..=n)
        .flat_map(|i| s.rhs[i].iter().copied().collect::<Vec<_>>())
        .collect();
    let exact = a.lu().solve(&DVector::from_vec(b)).unwrap();
    let scale = exact.amax();
    let error = |x: &[Vector6<f64>]| {
        (1..=n)
            .flat_map(|i| (0..6).map(move |r| (i, r)))
            .map(|(i, r)| (x[i][r] - exact[6 * (i - 1) + r]).abs() / scale)
            .fold(0.0, f64::max)
    };
    assert!(s.factor());
    let mut factored = vec![Vector6::zeros(); n + 1];
    s.precondition(&s.rhs.clone(), &mut factored);
    assert!(s.solve(2));
    (error(&s.change), error(&factored))
}

/// Nine bodies joined in a chain by stiff, damped scalar elements with a given increment.
fn chain(increment: f64) -> ChainSystem {
    let mut s = system(9);
    for i in 1..9 {
        s.add_scalar(
            &[row(i, i as f64), row(i - 1, 0.3 * i as f64)],
            800.0,
            3e5,
            increment,
        );
    }
    s
}

#[test]
fn the_arrowhead_solve_matches_a_dense_solve() {
    // a chain of 9 bodies: neighbour elements and top-body elements are factored exactly
    let mut s = chain(2.0);
    s.add_scalar(&[row(8, 1.0), row(5, 2.0), row(0, 3.0)], 500.0, 1e4, 0.0);
    assert!(s.far_blocks.is_empty());
    let (solved, _) = errors_against_dense(s);
    assert!(solved < 1e-10, "relative error {solved:e}");
}

#[test]
fn couplings_left_out_of_the_factor_are_recovered_by_the_refinement() {
    // a muscle over the head (8) and vertebrae 2, 3 and 6, heavily damped: 2–6 and 3–6 are far
    let mut s = chain(0.0);
    s.add_scalar(
        &[row(8, 0.5), row(6, 1.5), row(3, 2.5), row(2, 0.1)],
        2000.0,
        0.0,
        1.0,
    );
    // 6–3 and 6–2, and the three diagonals that took their bounds
    assert_eq!(s.far_blocks.len(), 5);
    let (solved, factored) = errors_against_dense(s);
    assert!(factored > 1e-2, "the factor alone is off by {factored:e}");
    assert!(solved < 1e-3, "relative error {solved:e} after refinement");
}

#[test]
fn two_rows_on_one_body_act_as_their_sum() {
    // rate = a·x₂ + b·x₂ + c·x₅ is (a + b)·x₂ + c·x₅: the same matrix, right side and far rows
    let (a, b, c) = (row(2, 0.4), row(2, 1.7), row(5, 2.2));
    let merged = JacobianRow {
        body: 2,
        row: a.row + b.row,
    };
    let mut split = system(9);
    split.add_scalar(&[a, c, b], 300.0, 2e4, 1.5);
    let mut summed = system(9);
    summed.add_scalar(&[merged, c], 300.0, 2e4, 1.5);
    let (split_a, summed_a) = (dense(&split), dense(&summed));
    assert!((&split_a - &summed_a).amax() < 1e-9 * summed_a.amax());
    for i in 1..9 {
        assert!((split.rhs[i] - summed.rhs[i]).amax() < 1e-12, "body {i}");
    }
    assert_eq!(split.far_blocks.len(), 3);
}

#[test]
fn a_kept_matrix_solves_a_new_right_hand_side_as_a_rebuilt_one() {
    // a step that keeps the matrix takes only the new forces and increments: its solution
    // is that of the same matrix built afresh with them
    let far = [row(8, 0.5), row(6, 1.5), row(3, 2.5), row(2, 0.1)];
    let build = |forces: f64, increment: f64| {
        let mut s = ChainSystem::new(9);
        let mass = (0..9).map(|i| {
            (
                0.4 + 0.1 * i as f64,
                Matrix3::identity() * 5e-4,
                Vector6::from_fn(|r, _| forces * ((i + r) as f64 - 3.0)),
            )
        });
        s.begin(1e-3, &[false; 9], mass);
        for i in 1..9 {
            s.add_scalar(
                &[row(i, i as f64), row(i - 1, 0.3 * i as f64)],
                800.0,
                3e5,
                0.0,
            );
        }
        s.add_scalar(&far, 2000.0, 0.0, increment);
        assert!(s.solve(2));
        s
    };
    let mut kept = build(1.0, 1.0);
    kept.begin_reuse((0..9).map(|i| Vector6::from_fn(|r, _| -2.0 * ((i + r) as f64 - 3.0))));
    kept.add_increment(&far, -4.0);
    assert!(kept.solve(2));
    let rebuilt = build(-2.0, -4.0);
    for i in 0..9 {
        assert!(
            (kept.change[i] - rebuilt.change[i]).amax() < 1e-12 * rebuilt.change[i].amax().max(1.0),
            "body {i}"
        );
    }
}

#[test]
fn the_factored_matrix_bounds_the_exact_one() {
    // with a far coupling, P − A is positive semidefinite, so P-preconditioned CG converges
    let mut s = system(9);
    s.add_scalar(&[row(2, 0.7), row(5, 1.9)], 300.0, 0.0, 0.0);
    let a = dense(&s);
    let mut p = DMatrix::zeros(48, 48);
    for i in 1..=8 {
        p.view_mut((6 * (i - 1), 6 * (i - 1)), (6, 6))
            .copy_from(&s.diag[i]);
    }
    let min = (p - a).symmetric_eigen().eigenvalues.min();
    assert!(min > -1e-12, "smallest eigenvalue {min}");
}
