//! The sink's policies and the solvers against dense solves.

use super::*;

#[test]
fn block_sink_drops_off_block_entries() {
    let mut s = JacobianSink::default();
    s.configure(false, 6, &[(0, 3), (3, 3)]);
    s.add(0, 4, 1.0);
    s.add(4, 4, 2.0);
    assert!(!s.keeps(0, 4));
    assert_eq!(s.values[9 + 4], 2.0);
    assert!(s.values[..9].iter().all(|&v| v == 0.0));
}

#[test]
fn full_and_block_solvers_agree_on_block_diagonal_matrix() {
    let blocks = [(0, 3), (3, 2)];
    let entries = [
        (0, 0, 4.0),
        (0, 1, 1.0),
        (1, 1, 3.0),
        (2, 2, 2.0),
        (1, 0, 0.5),
        (3, 3, 5.0),
        (4, 4, 1.0),
        (3, 4, 0.2),
    ];
    let mut sol = [Vec::new(), Vec::new()];
    for (k, full) in [false, true].into_iter().enumerate() {
        let mut s = JacobianSink::default();
        s.configure(full, 5, &blocks);
        for &(r, c, v) in &entries {
            s.add(r, c, v);
        }
        let mut ls = LinearSolver::default();
        ls.factor(&s).unwrap();
        let mut x = vec![1.0, 2.0, 3.0, 4.0, 5.0];
        ls.solve(&s, &mut x);
        sol[k] = x;
    }
    for i in 0..5 {
        assert!((sol[0][i] - sol[1][i]).abs() < 1e-12);
    }
}

#[test]
fn full_solver_reuses_symbolic_factorization_for_same_pattern() {
    let mut s = JacobianSink::default();
    s.configure(true, 2, &[(0, 2)]);
    let mut ls = LinearSolver::default();
    for scale in [1.0, 2.0, 3.0] {
        s.clear();
        s.add(0, 0, 2.0 * scale);
        s.add(1, 1, 1.0);
        s.add(0, 1, 0.5);
        ls.factor(&s).unwrap();
    }
    assert_eq!(ls.symbolic_count, 1);
}
