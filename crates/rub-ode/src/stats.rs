//! [`StepStats`], the work counts of an integration, summed field by field by
//! `AddAssign` (and `Sum` through it), so that no sum drops a field.

/// Work done by an integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StepStats {
    /// Accepted steps.
    pub steps: usize,
    /// Steps rejected by the error test.
    pub rejections: usize,
    /// Steps redone shorter to end at an event (not error-test rejections).
    pub event_retries: usize,
    /// Right-hand-side evaluations (including those for Jacobian differencing).
    pub rhs_calls: usize,
    /// Jacobian evaluations.
    pub jacobian_calls: usize,
    /// LU factorisations (RADAU5 counts its real and its complex LU as one each).
    pub factorisations: usize,
    /// Newton iterations (BDF and generalised-α: each one right-hand side and one solve;
    /// RADAU5: each three right-hand sides, one real and one complex solve).
    pub newton_iterations: usize,
    /// Events located.
    pub events: usize,
}

impl std::ops::AddAssign for StepStats {
    /// Adds every count; the destructuring names each field, so a field added to
    /// [`StepStats`] cannot be left out of a sum.
    fn add_assign(&mut self, more: Self) {
        let StepStats {
            steps,
            rejections,
            event_retries,
            rhs_calls,
            jacobian_calls,
            factorisations,
            newton_iterations,
            events,
        } = more;
        self.steps += steps;
        self.rejections += rejections;
        self.event_retries += event_retries;
        self.rhs_calls += rhs_calls;
        self.jacobian_calls += jacobian_calls;
        self.factorisations += factorisations;
        self.newton_iterations += newton_iterations;
        self.events += events;
    }
}

impl std::iter::Sum for StepStats {
    /// The total of the counts, field by field through [`AddAssign`](std::ops::AddAssign).
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        let mut total = StepStats::default();
        for more in iter {
            total += more;
        }
        total
    }
}

#[cfg(test)]
mod tests {
    use super::StepStats;

    #[test]
    fn step_stats_sum_keeps_every_field() {
        // Distinct primes per field: a dropped or swapped field changes the sum.
        let a = StepStats {
            steps: 2,
            rejections: 3,
            event_retries: 5,
            rhs_calls: 7,
            jacobian_calls: 11,
            factorisations: 13,
            newton_iterations: 17,
            events: 19,
        };
        let mut total = a;
        total += a;
        assert_eq!(
            total,
            StepStats {
                steps: 4,
                rejections: 6,
                event_retries: 10,
                rhs_calls: 14,
                jacobian_calls: 22,
                factorisations: 26,
                newton_iterations: 34,
                events: 38,
            }
        );
        // `Sum` of three copies goes through the same `AddAssign`: every field tripled.
        let tripled: StepStats = [a, a, a].into_iter().sum();
        assert_eq!(tripled.newton_iterations, 51);
        assert_eq!(tripled.events, 57);
        assert_eq!(tripled.steps, 6);
        assert_eq!(StepStats::default(), std::iter::empty().sum());
    }
}
