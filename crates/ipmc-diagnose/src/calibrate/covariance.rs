//! The linear algebra of the calibration's identifiability: the offset column projected
//! out of the parameter columns, joint standard errors `sqrt(s^2 (J^T J)^-1)_jj` of a
//! subset, and the covariance with the condition number of the column-scaled Jacobian.

use nalgebra::DMatrix;

/// `J` with its last column (the clock offset) projected out of the others.
pub(super) fn project_out_last(j: &DMatrix<f64>) -> DMatrix<f64> {
    let p = j.ncols() - 1;
    let o = j.column(p).clone_owned();
    let oo = o.dot(&o);
    let mut out = DMatrix::zeros(j.nrows(), p);
    for c in 0..p {
        let col = j.column(c);
        let k = if oo > 0.0 { col.dot(&o) / oo } else { 0.0 };
        out.set_column(c, &(col - k * &o));
    }
    out
}

/// Joint standard errors of the columns `set` of `j` (offset already projected out).
pub(super) fn joint_std(j: &DMatrix<f64>, set: &[usize], s2: f64) -> Vec<f64> {
    if set.is_empty() {
        return Vec::new();
    }
    let mut sub = DMatrix::zeros(j.nrows(), set.len());
    for (k, &c) in set.iter().enumerate() {
        sub.set_column(k, &j.column(c));
    }
    let jtj = sub.transpose() * &sub;
    match jtj.try_inverse() {
        Some(inv) => (0..set.len())
            .map(|k| (s2 * inv[(k, k)]).max(0.0).sqrt())
            .collect(),
        None => vec![f64::INFINITY; set.len()],
    }
}

/// `s^2 (J^T J)^-1` and the condition number of the column-scaled `J`.
pub(super) fn covariance(j: &DMatrix<f64>, s2: f64) -> (Option<DMatrix<f64>>, f64) {
    let mut scaled = j.clone();
    for c in 0..j.ncols() {
        let n = j.column(c).norm();
        if n > 0.0 {
            scaled.column_mut(c).scale_mut(1.0 / n);
        }
    }
    let sv = scaled.singular_values();
    let (mx, mn) = (sv.max(), sv.min());
    let cond = if mn > 0.0 { mx / mn } else { f64::INFINITY };
    let inv = (j.transpose() * j).try_inverse().map(|m| m * s2);
    (inv, cond)
}
