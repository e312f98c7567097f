//! Decoding a priority vector into a route (thesis §3.2.1, Figure 3.3; SPEC §3).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use serde::{Deserialize, Serialize};

use crate::context::{NEAR, TarContext};

/// How a priority vector becomes a route.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Decoder {
    /// The thesis: from the start, repeatedly move to the unvisited neighbour with the highest
    /// priority until the destination; a dead end is an infeasible route.
    Thesis,
    /// Only neighbours from which the destination stays reachable without revisiting and
    /// within the remaining budget are eligible: every decoded route is feasible when any is.
    #[default]
    BudgetAware,
}

/// A decoded route.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Decoded {
    /// Node indices from the start.
    pub route: Vec<usize>,
    /// Whether it reached the destination (false: the thesis decoder hit a dead end).
    pub complete: bool,
}

#[derive(Debug, PartialEq)]
struct Item(f64, usize);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then_with(|| o.1.cmp(&self.1))
    }
}

/// Reusable buffers of one decode.
#[derive(Debug, Default)]
pub struct Scratch {
    visited: Vec<bool>,
    g: Vec<f64>,
    stamp: Vec<u32>,
    generation: u32,
    heap: BinaryHeap<Item>,
    cands: Vec<(usize, usize)>,
    /// Waypoints by descending priority (ties by index), for the dense decode.
    order: Vec<usize>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// Runs `f` with this thread's decoding buffers.
pub(crate) fn with_scratch<R>(f: impl FnOnce(&mut Scratch) -> R) -> R {
    SCRATCH.with(|s| f(&mut s.borrow_mut()))
}

impl Scratch {
    fn reset(&mut self, n: usize) {
        if self.visited.len() != n {
            self.visited = vec![false; n];
            self.g = vec![f64::INFINITY; n];
            self.stamp = vec![0; n];
            self.generation = 0;
        } else {
            self.visited.iter_mut().for_each(|v| *v = false);
        }
    }
}

impl TarContext<'_> {
    /// Starts an A* search from `v` (static times as the heuristic): a fresh generation of
    /// stamps, `v` alone on the heap at `g = 0`; returns the generation.
    fn start_search(&self, v: usize, s: &mut Scratch) -> u32 {
        if s.g.len() != self.n {
            s.g = vec![f64::INFINITY; self.n];
            s.stamp = vec![0; self.n];
            s.generation = 0;
        }
        s.generation = s.generation.wrapping_add(1);
        if s.generation == 0 {
            s.stamp.iter_mut().for_each(|x| *x = 0);
            s.generation = 1;
        }
        s.heap.clear();
        s.g[v] = 0.0;
        s.stamp[v] = s.generation;
        s.heap.push(Item(self.dist_static[v], v));
        s.generation
    }

    /// Relaxes the edges out of `u` (popped at `s.g[u]`) of the search from `v` started in
    /// generation `gen_`: never over `blocked_edge`, never into a waypoint of `visited` (the
    /// destination excepted) or back into `v`.
    fn expand(
        &self,
        (u, v): (usize, usize),
        blocked_edge: Option<usize>,
        visited: &[bool],
        gen_: u32,
        s: &mut Scratch,
    ) {
        let (d, gu) = (self.destination, s.g[u]);
        for &(w, k) in &self.adjacency[u] {
            if Some(k) == blocked_edge || (w != d && (visited[w] || w == v)) {
                continue;
            }
            let ng = gu + self.edge_time[k] + self.node_time[w];
            if s.stamp[w] != gen_ || ng < s.g[w] {
                s.stamp[w] = gen_;
                s.g[w] = ng;
                let h = self.dist_static[w];
                if h.is_finite() {
                    s.heap.push(Item(ng + h, w));
                }
            }
        }
    }

    /// Whether the destination can be reached from `v` (its task done, at time `t`) through
    /// waypoints not in `visited`, never over edge `blocked_edge`, by `budget`: the answer of
    /// `t + remaining(v, blocked_edge) <= budget` without finding the fastest way. The A*
    /// search of [`remaining`](Self::remaining) stops as soon as it pops a waypoint whose
    /// static shortest-path tree path avoids every visited waypoint, `v` and the blocked edge
    /// (a way within `budget` exists), or one whose lower bound `g + h` already exceeds it
    /// (none does: the static times are a consistent heuristic).
    pub(crate) fn reaches_within(
        &self,
        v: usize,
        blocked_edge: Option<usize>,
        (t, budget): (f64, f64),
        visited: &[bool],
        s: &mut Scratch,
    ) -> bool {
        let d = self.destination;
        if v == d {
            return t <= budget;
        }
        // The static tree path from `u` avoids the visited waypoints, `v` (after the first
        // hop) and the blocked edge.
        let clean = |u: usize| {
            if !self.dist_static[u].is_finite() {
                return false;
            }
            let mut u = u;
            while u != d {
                let (w, k) = self.next_hop[u];
                if Some(k) == blocked_edge || (w != d && (visited[w] || w == v)) {
                    return false;
                }
                u = w;
            }
            true
        };
        if clean(v) {
            return t + self.dist_static[v] <= budget;
        }
        let gen_ = self.start_search(v, s);
        while let Some(Item(f, u)) = s.heap.pop() {
            if t + f > budget {
                return false;
            }
            if u == d {
                return true;
            }
            if u != v && clean(u) {
                return true;
            }
            self.expand((u, v), blocked_edge, visited, gen_, s);
        }
        false
    }

    /// Shortest time from `v` (its task done) to the destination (task done) through
    /// unvisited waypoints, never using edge `blocked_edge`: the static shortest-path tree
    /// when its path avoids every visited waypoint, an A* search (static times as the
    /// heuristic) otherwise. The reference [`reaches_within`](Self::reaches_within) is tested
    /// against.
    #[cfg(test)]
    fn remaining(&self, v: usize, blocked_edge: Option<usize>, s: &mut Scratch) -> f64 {
        let d = self.destination;
        if v == d {
            return 0.0;
        }
        // Fast path: the static tree path avoids visited nodes and the blocked edge.
        let mut u = v;
        let mut clean = self.dist_static[v].is_finite();
        while clean && u != d {
            let (w, k) = self.next_hop[u];
            if Some(k) == blocked_edge || (w != d && s.visited[w]) {
                clean = false;
            }
            u = w;
        }
        if clean {
            return self.dist_static[v];
        }
        let gen_ = self.start_search(v, s);
        while let Some(Item(_, u)) = s.heap.pop() {
            let gu = s.g[u];
            if u == d {
                return gu;
            }
            let visited = std::mem::take(&mut s.visited);
            self.expand((u, v), blocked_edge, &visited, gen_, s);
            s.visited = visited;
        }
        f64::INFINITY
    }

    /// Decodes `priorities` (one per waypoint) into a route with `decoder`.
    pub fn decode(&self, priorities: &[f64], decoder: Decoder, s: &mut Scratch) -> Decoded {
        let n = self.n;
        s.reset(n);
        s.order.clear();
        let (start, dest, closed) = (self.start, self.destination, self.closed);
        let budget = self.budget * (1.0 + 1e-12);
        let mut route = vec![start];
        s.visited[start] = true;
        let mut t = self.node_time[start];
        let mut cur = start;
        if !closed && start == dest {
            return Decoded {
                route,
                complete: true,
            };
        }
        loop {
            let eligible =
                |w: usize, s: &Scratch| !s.visited[w] || (closed && w == start && route.len() >= 3);
            let mut cands = std::mem::take(&mut s.cands);
            cands.clear();
            if self.adjacency[cur].len() > NEAR {
                // Dense: one sort of all waypoints per decode, filtered at each step (the
                // same order as sorting the neighbours).
                if s.order.len() != n {
                    s.order.clear();
                    s.order.extend(0..n);
                    s.order
                        .sort_by(|&a, &b| priorities[b].total_cmp(&priorities[a]).then(a.cmp(&b)));
                }
                for &w in &s.order {
                    if let Some(k) = self.edge(cur, w) {
                        if eligible(w, s) {
                            cands.push((w, k));
                        }
                    }
                }
            } else {
                for &(w, k) in &self.adjacency[cur] {
                    if eligible(w, s) {
                        cands.push((w, k));
                    }
                }
                cands.sort_by(|a, b| {
                    priorities[b.0]
                        .total_cmp(&priorities[a.0])
                        .then(a.0.cmp(&b.0))
                });
            }
            let mut chosen = None;
            for &(w, k) in &cands {
                match decoder {
                    Decoder::Thesis => {
                        chosen = Some((w, k));
                        break;
                    }
                    Decoder::BudgetAware => {
                        let t_new = t
                            + self.edge_time[k]
                            + if closed && w == start {
                                0.0
                            } else {
                                self.node_time[w]
                            };
                        if t_new + self.dist_static[w].min(f64::MAX) > budget
                            && !(closed && w == start)
                        {
                            continue; // even the unconstrained shortest completion is too long
                        }
                        if closed && w == start {
                            if t_new <= budget {
                                chosen = Some((w, k));
                                break;
                            }
                            continue;
                        }
                        // A closed tour must not come straight back along its first edge.
                        let blocked = if closed && cur == start {
                            Some(k)
                        } else {
                            None
                        };
                        let visited = std::mem::take(&mut s.visited);
                        let reaches = self.reaches_within(w, blocked, (t_new, budget), &visited, s);
                        s.visited = visited;
                        if reaches {
                            chosen = Some((w, k));
                            break;
                        }
                    }
                }
            }
            s.cands = cands;
            let Some((w, k)) = chosen else {
                // A closed tour that cannot (or need not) leave is the trivial tour.
                if closed && route.len() == 1 {
                    return Decoded {
                        route,
                        complete: true,
                    };
                }
                return Decoded {
                    route,
                    complete: false,
                };
            };
            t += self.edge_time[k];
            route.push(w);
            if w == dest {
                return Decoded {
                    route,
                    complete: true,
                };
            }
            t += self.node_time[w];
            s.visited[w] = true;
            cur = w;
        }
    }

    /// A priority vector that decodes to `route` (which must be feasible): waypoints on the
    /// route get descending priorities from 100, the destination the next, the others keep
    /// their order below. Used to seed populations with known routes.
    pub fn encode(&self, route: &[usize], background: &[f64]) -> Vec<f64> {
        let mut x: Vec<f64> = background.to_vec();
        let k = route.len();
        let floor = 100.0 - (k as f64 + 2.0);
        // Squeeze the background into [-200, floor - 1].
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        let span = if hi > lo { hi - lo } else { 1.0 };
        for v in &mut x {
            *v = -200.0 + (*v - lo) / span * (floor - 1.0 + 200.0);
        }
        for (i, &v) in route.iter().enumerate().skip(1) {
            x[v] = 100.0 - i as f64;
        }
        x
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use crate::objective::Objective;
    use armsp_environment::network::{Network, NetworkFile};

    /// A 6 × 5 grid of waypoints 100 m apart joined to their 4 neighbours, every second
    /// waypoint with a 20 s task: start at one corner, destination at the opposite one.
    fn grid() -> Network {
        let (w, h) = (6, 5);
        let mut nodes = Vec::new();
        let mut edges = Vec::new();
        for j in 0..h {
            for i in 0..w {
                let id = j * w + i;
                let task = if id % 2 == 0 {
                    r#", "task": {"value": 1, "duration_s": 20}"#
                } else {
                    ""
                };
                nodes.push(format!(
                    r#"{{"id": {id}, "x": {}, "y": {}{task}}}"#,
                    100 * i,
                    100 * j
                ));
                if i + 1 < w {
                    edges.push(format!(r#"{{"from": {id}, "to": {}}}"#, id + 1));
                }
                if j + 1 < h {
                    edges.push(format!(r#"{{"from": {id}, "to": {}}}"#, id + w));
                }
            }
        }
        let json = format!(
            r#"{{"speed_mps": 1, "budget_s": 100000, "start": 0, "destination": {}, "nodes": [{}], "edges": [{}]}}"#,
            w * h - 1,
            nodes.join(","),
            edges.join(",")
        );
        let file: NetworkFile = serde_json::from_str(&json).unwrap();
        Network::from_file(&file).unwrap()
    }

    /// The bounded search answers exactly what comparing the fastest completion with the
    /// budget answers, over 3000 random visited sets, start waypoints, blocked edges and
    /// budgets — among them budgets equal to the fastest completion, and just below it.
    #[test]
    fn reaching_within_the_budget_is_the_fastest_completion_compared() {
        let net = grid();
        let ctx = TarContext::new(&net, Objective::default(), Decoder::BudgetAware, false);
        use rand::RngExt as _;
        let mut rng = armsp_metaheur::rng::seeded(11);
        let mut next = |k: usize| rng.random_range(0..k);
        let mut s = Scratch::default();
        let (mut reached, mut not) = (0, 0);
        for _ in 0..3000 {
            s.reset(ctx.n);
            for v in 0..ctx.n {
                if v != ctx.destination && next(3) == 0 {
                    s.visited[v] = true;
                }
            }
            let v = next(ctx.n);
            let blocked = (next(2) == 0).then(|| next(ctx.edge_time.len()));
            let t = 10.0 * next(50) as f64;
            let fastest = ctx.remaining(v, blocked, &mut s);
            // No way at all (walled in by visited waypoints): any finite budget.
            let f = if fastest.is_finite() { fastest } else { 1e9 };
            for budget in [
                t + f,
                t + f - 1e-9,
                t + f * 0.9,
                t + 2000.0 * next(4) as f64,
            ] {
                let want = t + fastest <= budget;
                let visited = s.visited.clone();
                assert_eq!(
                    ctx.reaches_within(v, blocked, (t, budget), &visited, &mut s),
                    want,
                    "from {v}, blocked {blocked:?}, t {t}, budget {budget}, fastest {fastest}"
                );
                if want { reached += 1 } else { not += 1 }
            }
        }
        assert!(reached > 1000 && not > 1000, "{reached} reached, {not} not");
    }
}
