//! How well a few shown plans cover the range of preferences the system did not optimise.

/// Coverage of one latent preference.
#[derive(Clone, Debug, PartialEq)]
pub struct PrefCoverage {
    /// Share of Π_all's value range that the shown plans span, in [0, 1] (1 when every plan
    /// has the same value).
    pub span: f64,
    /// Whether a shown plan lies in Π_all's best 10% for this preference (lowest values).
    pub best10: bool,
    /// Lowest and highest value over all plans.
    pub all: (i64, i64),
    /// Lowest and highest value over the shown plans.
    pub shown: (i64, i64),
}

/// Coverage of a set of latent preferences.
#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    /// Per preference, in order.
    pub per_pref: Vec<PrefCoverage>,
    /// Mean of [`PrefCoverage::span`]: the headline coverage.
    pub mean_span: f64,
    /// Share of preferences with a shown plan in the best 10%.
    pub best10_share: f64,
}

/// Coverage of the plans `shown` (indices into the plans) for each preference's values
/// `values[k][plan]`. An empty `shown` set covers nothing.
pub fn coverage(values: &[Vec<i64>], shown: &[usize]) -> Coverage {
    let per_pref: Vec<PrefCoverage> = values
        .iter()
        .map(|v| {
            let lo = v.iter().copied().min().unwrap_or(0);
            let hi = v.iter().copied().max().unwrap_or(0);
            let s: Vec<i64> = shown.iter().map(|&i| v[i]).collect();
            let (slo, shi) = (
                s.iter().copied().min().unwrap_or(0),
                s.iter().copied().max().unwrap_or(0),
            );
            let span = if s.is_empty() {
                0.0
            } else if hi == lo {
                1.0
            } else {
                (shi - slo) as f64 / (hi - lo) as f64
            };
            let mut sorted = v.clone();
            sorted.sort_unstable();
            let cut = sorted
                .get((sorted.len() as f64 * 0.1).ceil().max(1.0) as usize - 1)
                .copied()
                .unwrap_or(i64::MIN);
            PrefCoverage {
                span,
                best10: s.iter().any(|&x| x <= cut),
                all: (lo, hi),
                shown: (slo, shi),
            }
        })
        .collect();
    let k = per_pref.len().max(1) as f64;
    Coverage {
        mean_span: per_pref.iter().map(|p| p.span).sum::<f64>() / k,
        best10_share: per_pref.iter().filter(|p| p.best10).count() as f64 / k,
        per_pref,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn span_and_best_tenth() {
        // 20 plans, values 0..20; best 10% = values 0 and 1.
        let v: Vec<i64> = (0..20).collect();
        let c = coverage(std::slice::from_ref(&v), &[5, 15]);
        assert!((c.per_pref[0].span - 10.0 / 19.0).abs() < 1e-12);
        assert!(!c.per_pref[0].best10);
        assert!(coverage(std::slice::from_ref(&v), &[1, 9]).per_pref[0].best10);
        let c = coverage(&[v.clone(), vec![7; 20]], &[0, 19]);
        assert_eq!(c.per_pref[0].span, 1.0);
        assert!(c.per_pref[0].best10);
        assert_eq!(c.per_pref[1].span, 1.0);
        assert!(c.per_pref[1].best10);
        assert_eq!(c.mean_span, 1.0);
        assert_eq!(coverage(&[v], &[]).mean_span, 0.0);
    }
}
