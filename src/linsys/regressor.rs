//! Lagged regressor matrices: every least-squares fit of a difference equation (ARX, the
//! order grid, the PEM start-up regressions) builds its `Phi` here, column `c` at row `r`
//! being `sign_c * s_c(t0 + r - lag_c)`.

use nalgebra::DMatrix;

/// One regressor column: `sign * signal(t - lag)`.
#[derive(Clone, Copy, Debug)]
pub struct Column<'a> {
    /// The signal, sample 0 first.
    pub signal: &'a [f64],
    /// +1 or -1 (the ARX convention regresses on `-y(t-j)`).
    pub sign: f64,
    /// Delay in samples.
    pub lag: usize,
}

/// A block of consecutive lags `sign * s(t - first) .. sign * s(t - first - count + 1)`.
#[derive(Clone, Copy, Debug)]
pub struct Lags<'a> {
    /// The signal, sample 0 first.
    pub signal: &'a [f64],
    /// +1 or -1.
    pub sign: f64,
    /// Smallest delay in samples.
    pub first: usize,
    /// Number of columns.
    pub count: usize,
}

impl<'a> Lags<'a> {
    /// The largest delay of the block (0 for an empty block).
    pub fn max_lag(&self) -> usize {
        if self.count == 0 {
            0
        } else {
            self.first + self.count - 1
        }
    }

    /// The block's columns, smallest delay first.
    pub fn columns(&self) -> impl Iterator<Item = Column<'a>> + '_ {
        (0..self.count).map(|k| Column {
            signal: self.signal,
            sign: self.sign,
            lag: self.first + k,
        })
    }
}

/// The ARX regressor `-y(t-1) .. -y(t-na), u_1(t-nk_1) .. u_1(t-nk_1-nb_1+1), u_2 ..` as
/// blocks (inputs paired with `nb` and `nk` in order).
pub fn arx_lags<'a>(
    y: &'a [f64],
    inputs: &'a [Vec<f64>],
    na: usize,
    nb: &[usize],
    nk: &[usize],
) -> Vec<Lags<'a>> {
    let mut blocks = vec![Lags {
        signal: y,
        sign: -1.0,
        first: 1,
        count: na,
    }];
    for ((u, &count), &first) in inputs.iter().zip(nb).zip(nk) {
        blocks.push(Lags {
            signal: u,
            sign: 1.0,
            first,
            count,
        });
    }
    blocks
}

/// The columns of `blocks`, block after block.
pub fn columns<'a>(blocks: &[Lags<'a>]) -> Vec<Column<'a>> {
    blocks.iter().flat_map(|b| b.columns()).collect()
}

/// The first row where every column exists: the largest lag.
pub fn first_row(columns: &[Column<'_>]) -> usize {
    columns.iter().map(|c| c.lag).max().unwrap_or(0)
}

/// `Phi` over rows `t0..n` (`t0 >= first_row(columns)`, every signal at least `n` long):
/// `Phi[(r, c)] = sign_c * s_c(t0 + r - lag_c)`.
pub fn matrix(columns: &[Column<'_>], t0: usize, n: usize) -> DMatrix<f64> {
    let rows = n.saturating_sub(t0);
    let mut m = DMatrix::zeros(rows, columns.len());
    if rows == 0 {
        return m;
    }
    for (j, c) in columns.iter().enumerate() {
        let src = &c.signal[t0 - c.lag..n - c.lag];
        for (dst, v) in m.column_mut(j).iter_mut().zip(src) {
            *dst = c.sign * v;
        }
    }
    m
}

/// One row `phi(t)` into a reused buffer (`t >= first_row(columns)`).
pub fn row(columns: &[Column<'_>], t: usize, out: &mut Vec<f64>) {
    out.clear();
    out.extend(columns.iter().map(|c| c.sign * c.signal[t - c.lag]));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arx_regressor_has_the_textbook_layout() {
        let y: Vec<f64> = (0..8).map(|t| t as f64).collect();
        let u: Vec<f64> = (0..8).map(|t| 10.0 * t as f64).collect();
        let inputs = vec![u];
        let cols = columns(&arx_lags(&y, &inputs, 2, &[2], &[3]));
        // -y(t-1), -y(t-2), u(t-3), u(t-4): rows from t = 4.
        assert_eq!(first_row(&cols), 4);
        let m = matrix(&cols, 4, 8);
        assert_eq!(m.shape(), (4, 4));
        for r in 0..4 {
            let t = (4 + r) as f64;
            let want = [-(t - 1.0), -(t - 2.0), 10.0 * (t - 3.0), 10.0 * (t - 4.0)];
            for (c, w) in want.iter().enumerate() {
                assert_eq!(m[(r, c)], *w, "row {r} col {c}");
            }
        }
        let mut phi = Vec::new();
        row(&cols, 6, &mut phi);
        assert_eq!(phi, vec![-5.0, -4.0, 30.0, 20.0]);
        // Empty blocks contribute nothing.
        assert!(columns(&arx_lags(&y, &inputs, 0, &[0], &[1])).is_empty());
    }
}
