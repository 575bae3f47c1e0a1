//! Pareto (non-dominated) sets of designs scored on two quantities, both to be minimised.

/// Indices of the points no other point dominates: q dominates p when q is no worse in both
/// quantities and strictly better in one. Points with a non-finite quantity are never on the
/// front. Equal points are all kept (neither dominates the other). O(n log n): sort by the first
/// quantity (ties by the second), then keep each point whose second quantity is below every
/// second quantity seen so far at a strictly smaller first quantity.
pub fn non_dominated(points: &[[f64; 2]]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].iter().all(|v| v.is_finite()))
        .collect();
    order.sort_by(|&a, &b| {
        let (p, q) = (points[a], points[b]);
        p[0].total_cmp(&q[0])
            .then(p[1].total_cmp(&q[1]))
            .then(a.cmp(&b))
    });
    let mut front = Vec::new();
    // The least second quantity among points with a strictly smaller first quantity, and among
    // the points of the current run of equal first quantities.
    let mut best_before = f64::INFINITY;
    let mut k = 0;
    while k < order.len() {
        let first = points[order[k]][0];
        let mut end = k;
        while end < order.len() && points[order[end]][0] == first {
            end += 1;
        }
        // Within a run of equal first quantities only the least second quantity survives (its
        // ties too), and only if it beats every point before the run.
        let least = points[order[k]][1];
        if least < best_before {
            for &i in &order[k..end] {
                if points[i][1] == least {
                    front.push(i);
                }
            }
        }
        best_before = best_before.min(least);
        k = end;
    }
    front.sort_unstable();
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The front by the definition, O(n²).
    fn brute(points: &[[f64; 2]]) -> Vec<usize> {
        let dominates =
            |q: [f64; 2], p: [f64; 2]| q[0] <= p[0] && q[1] <= p[1] && (q[0] < p[0] || q[1] < p[1]);
        (0..points.len())
            .filter(|&i| points[i].iter().all(|v| v.is_finite()))
            .filter(|&i| !points.iter().any(|&q| dominates(q, points[i])))
            .collect()
    }

    #[test]
    fn matches_the_definition_on_a_lattice_with_ties() {
        // A deterministic scatter on a coarse lattice: many exact ties in either quantity.
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) % 13) as f64
        };
        for n in [0, 1, 2, 5, 40, 300] {
            let pts: Vec<[f64; 2]> = (0..n).map(|_| [next(), next()]).collect();
            assert_eq!(non_dominated(&pts), brute(&pts), "n = {n}");
        }
    }

    #[test]
    fn non_finite_points_are_never_on_the_front() {
        let pts = [
            [1.0, f64::NAN],
            [2.0, 2.0],
            [f64::INFINITY, 0.0],
            [3.0, 1.0],
        ];
        assert_eq!(non_dominated(&pts), vec![1, 3]);
    }
}
