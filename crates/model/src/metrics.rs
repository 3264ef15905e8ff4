//! Plan-set metrics of the paper's Table I: L1 distance over start times, normalised L1
//! averaged over all pairs, makespan mean and standard deviation.

/// `Σ_i |a_i − b_i|` over start times indexed like the problem's tasks.
pub fn l1(a: &[i64], b: &[i64]) -> i64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
}

/// Mean and (population) standard deviation of a stream of numbers, without storing them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// How many numbers.
    pub count: usize,
    /// Their mean (0 when there are none).
    pub mean: f64,
    /// Their population standard deviation (0 when fewer than two).
    pub sd: f64,
}

/// Welford's running mean and variance.
#[derive(Clone, Copy, Debug, Default)]
struct Running {
    count: usize,
    mean: f64,
    m2: f64,
}

impl Running {
    fn push(&mut self, x: f64) {
        self.count += 1;
        let d = x - self.mean;
        self.mean += d / self.count as f64;
        self.m2 += d * (x - self.mean);
    }
    fn stats(self) -> Stats {
        Stats {
            count: self.count,
            mean: self.mean,
            sd: if self.count > 1 {
                (self.m2 / self.count as f64).sqrt()
            } else {
                0.0
            },
        }
    }
}

/// Statistics of `values`.
pub fn stats(values: impl IntoIterator<Item = f64>) -> Stats {
    let mut r = Running::default();
    for v in values {
        r.push(v);
    }
    r.stats()
}

/// Normalised L1 diversity of a plan set: `L1(π, π') / (n · t_opt)` over all unordered pairs
/// of `plans` (start-time vectors), as mean and standard deviation. O(n·P²) time, O(1) extra
/// memory. `count` is 0 for fewer than two plans.
pub fn normalised_l1(plans: &[Vec<i64>], t_opt: i64) -> Stats {
    let mut r = Running::default();
    for (i, a) in plans.iter().enumerate() {
        let scale = (a.len() as f64) * (t_opt.max(1) as f64);
        for b in &plans[i + 1..] {
            r.push(l1(a, b) as f64 / scale);
        }
    }
    r.stats()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn l1_and_normalisation() {
        assert_eq!(l1(&[0, 5, 10], &[3, 5, 4]), 9);
        let plans = vec![vec![0, 0], vec![10, 0], vec![0, 10]];
        // Pair distances 10, 10, 20; n·t_opt = 2·10.
        let s = normalised_l1(&plans, 10);
        assert_eq!(s.count, 3);
        assert!((s.mean - (0.5 + 0.5 + 1.0) / 3.0).abs() < 1e-12);
        let expected_sd = {
            let m = s.mean;
            (((0.5 - m).powi(2) * 2.0 + (1.0 - m).powi(2)) / 3.0).sqrt()
        };
        assert!((s.sd - expected_sd).abs() < 1e-12);
        assert_eq!(normalised_l1(&plans[..1], 10).count, 0);
    }

    #[test]
    fn streaming_stats_match_two_pass() {
        let xs = [3.0, 7.0, 7.0, 19.0, -2.5];
        let s = stats(xs);
        let mean = xs.iter().sum::<f64>() / 5.0;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 5.0;
        assert!((s.mean - mean).abs() < 1e-12 && (s.sd - var.sqrt()).abs() < 1e-12);
    }
}
