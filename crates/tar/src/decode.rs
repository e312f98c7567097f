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
    /// Marks exactly the waypoints of `route` as visited (the closing start of a closed tour
    /// stays visited).
    pub(crate) fn sync_visited(&mut self, n: usize, route: &[usize], _closed: bool) {
        self.reset(n);
        for &v in route {
            self.visited[v] = true;
        }
    }

    /// Whether `v` is marked visited.
    pub(crate) fn is_visited(&self, v: usize) -> bool {
        self.visited[v]
    }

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
    /// Shortest time from `v` (its task done) to the destination (task done) through
    /// unvisited waypoints, never using edge `blocked_edge`: the static shortest-path tree
    /// when its path avoids every visited waypoint, an A* search (static times as the
    /// heuristic) otherwise.
    pub(crate) fn remaining_public(
        &self,
        v: usize,
        blocked_edge: Option<usize>,
        s: &mut Scratch,
    ) -> f64 {
        self.remaining(v, blocked_edge, s)
    }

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
        s.generation = s.generation.wrapping_add(1);
        if s.generation == 0 {
            s.stamp.iter_mut().for_each(|x| *x = 0);
            s.generation = 1;
        }
        let gen_ = s.generation;
        s.heap.clear();
        s.g[v] = 0.0;
        s.stamp[v] = gen_;
        s.heap.push(Item(self.dist_static[v], v));
        while let Some(Item(_, u)) = s.heap.pop() {
            let gu = s.g[u];
            if u == d {
                return gu;
            }
            for &(w, k) in &self.adjacency[u] {
                if Some(k) == blocked_edge || (w != d && (s.visited[w] || w == v)) {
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
                        if t_new + self.remaining(w, blocked, s) <= budget {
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
