//! Exact separation of subtour elimination constraints on a fractional
//! solution of the routing LP.
//!
//! Pieces are nodes 1..=p, home is node 0. Every piece has in-degree 1 in
//! the LP (its assignment row and flow balance), so for a set S of pieces
//! Σ_{i≠j∈S} X_ij ≤ |S| − 1 holds exactly when the arcs entering S carry at
//! least 1. A violated set is therefore a home→t cut of capacity < 1, found
//! by one max-flow per piece t.

/// Cuts of capacity below this (instead of 1) are reported: smaller
/// violations would only feed the LP numerically meaningless rows.
const MIN_VIOLATION: f64 = 1e-3;

/// The piece sets S whose subtour constraint the flow violates: some t ∈ S
/// gets less than `demand[t]` from outside S. `home[i]` is the flow home →
/// P_i and `link[i][j]` the flow D_i → P_j. With every demand 1 and flows
/// summed over arms these are the SECs above; with one arm's flows and its
/// y_k as demand they are that arm's generalised SECs
/// Σ_{i≠j∈S} x_k(D_i,P_j) ≤ Σ_{i∈S∖{t}} y_ki. Returns distinct (S sorted, t).
pub(crate) fn violated_sets(
    home: &[f64],
    link: &[Vec<f64>],
    demand: &[f64],
) -> Vec<(Vec<usize>, usize)> {
    let p = home.len();
    let n = p + 1;
    // Capacities on nodes 0 = home, 1 + i = piece i.
    let mut cap = vec![vec![0.0; n]; n];
    for i in 0..p {
        cap[0][i + 1] = home[i];
        for j in (0..p).filter(|&j| j != i) {
            cap[i + 1][j + 1] = link[i][j];
        }
    }
    let mut sets: Vec<(Vec<usize>, usize)> = Vec::new();
    for t in 1..n {
        if demand[t - 1] < MIN_VIOLATION {
            continue;
        }
        let (flow, reachable) = max_flow(&cap, 0, t);
        if flow < demand[t - 1] - MIN_VIOLATION {
            let set: Vec<usize> = (1..n).filter(|&v| !reachable[v]).map(|v| v - 1).collect();
            if !sets.iter().any(|(s, _)| *s == set) {
                sets.push((set, t - 1));
            }
        }
    }
    sets
}

/// Edmonds–Karp on a dense graph: the max flow from `s` to `t` and which
/// nodes the residual graph still reaches from `s` (the source side of a
/// minimum cut).
fn max_flow(cap: &[Vec<f64>], s: usize, t: usize) -> (f64, Vec<bool>) {
    const EPS: f64 = 1e-9;
    let n = cap.len();
    let mut res = cap.to_vec();
    let mut total = 0.0;
    loop {
        let mut parent = vec![usize::MAX; n];
        parent[s] = s;
        let mut queue = std::collections::VecDeque::from([s]);
        while let Some(u) = queue.pop_front() {
            for v in 0..n {
                if parent[v] == usize::MAX && res[u][v] > EPS {
                    parent[v] = u;
                    queue.push_back(v);
                }
            }
        }
        if parent[t] == usize::MAX {
            let reachable = parent.iter().map(|&p| p != usize::MAX).collect();
            return (total, reachable);
        }
        let mut push = f64::INFINITY;
        let mut v = t;
        while v != s {
            push = push.min(res[parent[v]][v]);
            v = parent[v];
        }
        let mut v = t;
        while v != s {
            let u = parent[v];
            res[u][v] -= push;
            res[v][u] += push;
            v = u;
        }
        total += push;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_fractional_and_integral_cycles_and_nothing_on_paths() {
        // Home → 0 → 1 → home is a path; 2 ⇄ 3 is an integral 2-cycle.
        let mut link = vec![vec![0.0; 5]; 5];
        link[0][1] = 1.0;
        link[2][3] = 1.0;
        link[3][2] = 1.0;
        // 4 gets half its in-flow from home and half from a loop on itself via 2? No:
        // a fractional cycle 4 → 4 is impossible, so split 4's in-flow 0.5 home, 0.5 from 1.
        link[1][4] = 0.5;
        let home = [1.0, 0.0, 0.0, 0.0, 0.5];
        let ones = [1.0; 5];
        let sets = violated_sets(&home, &link, &ones);
        assert_eq!(sets, vec![(vec![2, 3], 2)]);
        // A fractional cycle: 0 ⇄ 1 at 0.7 each, home feeds each 0.3.
        let mut link = vec![vec![0.0; 2]; 2];
        link[0][1] = 0.7;
        link[1][0] = 0.7;
        assert_eq!(
            violated_sets(&[0.3, 0.3], &link, &[1.0; 2]),
            vec![(vec![0, 1], 0)]
        );
        // One arm's flows with y = 0.6: 0.5 around the cycle, 0.1 from home
        // each; the generalised SEC needs 0.6 into S and gets 0.2.
        let cycle = [vec![0.0, 0.5], vec![0.5, 0.0]];
        assert_eq!(
            violated_sets(&[0.1, 0.1], &cycle, &[0.6; 2]),
            vec![(vec![0, 1], 0)]
        );
        assert!(violated_sets(&[0.1, 0.1], &cycle, &[0.15; 2]).is_empty());
        let path = [vec![0.0, 1.0], vec![0.0, 0.0]];
        assert!(violated_sets(&[1.0, 0.0], &path, &[1.0; 2]).is_empty());
    }
}
