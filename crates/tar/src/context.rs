//! Everything the TAR's solvers share about one network: dense lookups, static shortest
//! times, the objective, and route evaluation (decode, improve, cost) with a memo.

use std::collections::HashMap;
use std::sync::Mutex;

use armsp_environment::network::Network;

use crate::decode::{Decoded, Decoder};
use crate::objective::{Objective, WeightScale};

const NO_EDGE: u32 = u32::MAX;

/// Length of a neighbour list: a waypoint with more neighbours than this (a dense network,
/// such as an orienteering instance's complete graph) offers the route improvement and the
/// decoder only its nearest `NEAR` (by edge time) as candidates for a new edge; a waypoint
/// with at most this many offers all of them, in the network's order. Measured in
/// `docs/benchmarks.md` ("The TAR on dense networks").
pub const NEAR: usize = 12;

/// A route as evaluated: its time, weight and cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluated {
    /// Node indices (after the improvement step, if on).
    pub route: Vec<usize>,
    /// Route time, seconds.
    pub time_s: f64,
    /// Route weight.
    pub weight: f64,
    /// Cost under the objective.
    pub cost: f64,
    /// Whether it reached the destination.
    pub complete: bool,
    /// Whether the improvement step changed the decoded route.
    pub improved: bool,
}

/// Precomputed view of a network for fast decoding and evaluation.
pub struct TarContext<'a> {
    /// The network.
    pub net: &'a Network,
    pub(crate) n: usize,
    pub(crate) start: usize,
    pub(crate) destination: usize,
    pub(crate) closed: bool,
    pub(crate) budget: f64,
    /// `(neighbour, edge)` per node (removed edges excluded).
    pub(crate) adjacency: Vec<Vec<(usize, usize)>>,
    /// Candidate list per node: its adjacency when it has at most [`NEAR`] neighbours, else
    /// its `NEAR` nearest `(neighbour, edge)` by edge time (ties by index).
    pub(crate) near: Vec<Vec<(usize, usize)>>,
    /// Whether some node has more than [`NEAR`] neighbours (the candidate lists are cut).
    pub(crate) dense: bool,
    /// Dense networks: each node's adjacency sorted by edge time (ties by neighbour index), as
    /// `(neighbour, edge, its place in the adjacency)`; empty on a sparse network.
    pub(crate) by_time: Vec<Vec<(usize, usize, usize)>>,
    /// Dense networks: by how much an edge `(a, v)` can outlast the way round through a third
    /// node, `max t(a, v) − t(a, b) − t(b, v)` (0 when the edge times keep the triangle
    /// inequality), and the least node time (≤ 0): what bounds an insertion's added time from
    /// below (local.rs, `insertion_bound`).
    pub(crate) triangle_slack: f64,
    pub(crate) node_time_floor: f64,
    /// Whether some active edge carries weight (a 2-opt move can change the route's weight,
    /// so time alone cannot prune it).
    pub(crate) edge_weighted: bool,
    edge_matrix: Vec<u32>,
    pub(crate) edge_time: Vec<f64>,
    pub(crate) edge_weight: Vec<f64>,
    pub(crate) node_time: Vec<f64>,
    pub(crate) node_weight: Vec<f64>,
    /// Static shortest time from each node to the destination, and the next hop `(node, edge)`.
    pub(crate) dist_static: Vec<f64>,
    pub(crate) next_hop: Vec<(usize, usize)>,
    /// The objective.
    pub objective: Objective,
    /// Scales of the max-weight cost.
    pub scale: WeightScale,
    /// The decoder.
    pub decoder: Decoder,
    /// Whether evaluation applies the route-improvement step.
    pub improve: bool,
    memo: Mutex<HashMap<Vec<u32>, Evaluated>>,
}

thread_local! {
    /// The memo's lookup key, reused by every evaluation on this thread.
    static MEMO_KEY: std::cell::RefCell<Vec<u32>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl<'a> TarContext<'a> {
    /// Precomputes `net` for `objective` and `decoder`, with or without route improvement.
    pub fn new(net: &'a Network, objective: Objective, decoder: Decoder, improve: bool) -> Self {
        let n = net.node_count();
        let mut edge_matrix = vec![NO_EDGE; n * n];
        let adjacency: Vec<Vec<(usize, usize)>> =
            (0..n).map(|v| net.neighbours(v).to_vec()).collect();
        for (k, e) in net.active_edges() {
            edge_matrix[e.a * n + e.b] = k as u32;
            edge_matrix[e.b * n + e.a] = k as u32;
        }
        let edge_time: Vec<f64> = net.edges().iter().map(|e| e.time_s).collect();
        let dense = adjacency.iter().any(|a| a.len() > NEAR);
        let by_time: Vec<Vec<(usize, usize, usize)>> = if dense {
            adjacency
                .iter()
                .map(|a| {
                    let mut l: Vec<(usize, usize, usize)> = a
                        .iter()
                        .enumerate()
                        .map(|(idx, &(v, k))| (v, k, idx))
                        .collect();
                    l.sort_by(|x, y| {
                        edge_time[x.1]
                            .total_cmp(&edge_time[y.1])
                            .then(x.0.cmp(&y.0))
                            .then(x.2.cmp(&y.2))
                    });
                    l
                })
                .collect()
        } else {
            Vec::new()
        };
        let near: Vec<Vec<(usize, usize)>> = adjacency
            .iter()
            .enumerate()
            .map(|(v, a)| {
                if a.len() <= NEAR {
                    return a.clone();
                }
                by_time[v][..NEAR].iter().map(|&(w, k, _)| (w, k)).collect()
            })
            .collect();
        let triangle_slack = if dense {
            let edge_at = |a: usize, b: usize| {
                let k = edge_matrix[a * n + b];
                (k != NO_EDGE).then_some(k as usize)
            };
            let mut slack = 0.0f64;
            for adj in &adjacency {
                for &(v, e1) in adj {
                    for &(b, o) in adj {
                        if b == v {
                            continue;
                        }
                        if let Some(k) = edge_at(b, v) {
                            slack = slack.max(edge_time[e1] - edge_time[o] - edge_time[k]);
                        }
                    }
                }
            }
            slack
        } else {
            0.0
        };
        let edge_weighted = net.active_edges().any(|(_, e)| e.weight != 0.0);
        let edge_weight: Vec<f64> = net.edges().iter().map(|e| e.weight).collect();
        let node_time: Vec<f64> = (0..n).map(|v| net.node_time(v)).collect();
        let node_time_floor = node_time.iter().copied().fold(0.0, f64::min);
        let node_weight: Vec<f64> = (0..n).map(|v| net.node_weight(v)).collect();
        let dest = net.destination;
        let dist_static = net.shortest_times_to(dest, |_| false);
        // Next hop towards the destination on a shortest path (ties by neighbour index).
        let next_hop: Vec<(usize, usize)> = (0..n)
            .map(|v| {
                if v == dest {
                    return (dest, usize::MAX);
                }
                let mut best = (dest, usize::MAX);
                let mut bd = f64::INFINITY;
                for &(w, k) in &adjacency[v] {
                    let d =
                        edge_time[k] + node_time[w] + if w == dest { 0.0 } else { dist_static[w] };
                    if d < bd - 1e-12 {
                        bd = d;
                        best = (w, k);
                    }
                }
                best
            })
            .collect();
        let positive: Vec<f64> = net
            .active_edges()
            .map(|(_, e)| e.weight)
            .chain(node_weight.iter().copied())
            .filter(|w| *w > 0.0)
            .collect();
        let total = positive.iter().sum::<f64>() + 1.0;
        let min_w = positive.iter().copied().fold(f64::INFINITY, f64::min);
        let scale = WeightScale {
            total,
            time_epsilon: if min_w.is_finite() {
                1e-6 * min_w
            } else {
                1e-6
            },
        };
        TarContext {
            net,
            n,
            start: net.start,
            destination: dest,
            closed: net.is_closed_tour(),
            budget: net.budget_s,
            adjacency,
            near,
            dense,
            by_time,
            triangle_slack,
            node_time_floor,
            edge_weighted,
            edge_matrix,
            edge_time,
            edge_weight,
            node_time,
            node_weight,
            dist_static,
            next_hop,
            objective,
            scale,
            decoder,
            improve,
            memo: Mutex::new(HashMap::new()),
        }
    }

    /// Number of waypoints.
    pub fn node_count(&self) -> usize {
        self.n
    }

    /// The edge between `a` and `b`.
    #[inline]
    pub(crate) fn edge(&self, a: usize, b: usize) -> Option<usize> {
        let k = self.edge_matrix[a * self.n + b];
        (k != NO_EDGE).then_some(k as usize)
    }

    /// Time and weight of a route (the start's and every visited node's task included once).
    pub fn time_weight(&self, route: &[usize]) -> (f64, f64) {
        let closed = route.len() > 1 && route.first() == route.last();
        let body = if closed {
            &route[..route.len() - 1]
        } else {
            route
        };
        let mut t: f64 = body.iter().map(|&v| self.node_time[v]).sum();
        let mut w: f64 = body.iter().map(|&v| self.node_weight[v]).sum();
        for p in route.windows(2) {
            if let Some(k) = self.edge(p[0], p[1]) {
                t += self.edge_time[k];
                w += self.edge_weight[k];
            }
        }
        (t, w)
    }

    /// The solver's cost of a route of time `t` and weight `w`.
    #[inline]
    pub fn cost_of(&self, t: f64, w: f64) -> f64 {
        self.objective.cost(t, w, self.budget, &self.scale)
    }

    /// A decoded route's time, weight and cost as it is, without the improvement step; a
    /// route that never reached the destination costs the dead end's cost.
    pub fn costed(&self, d: Decoded) -> Evaluated {
        let (t, w) = self.time_weight(&d.route);
        Evaluated {
            cost: if d.complete {
                self.cost_of(t, w)
            } else {
                self.objective.dead_end_cost(&self.scale)
            },
            route: d.route,
            time_s: t,
            weight: w,
            complete: d.complete,
            improved: false,
        }
    }

    /// Evaluates a decoded route: improvement (memoised — the result depends on the route
    /// only, so the memo never changes a result) and cost.
    pub fn evaluate_route(&self, d: Decoded) -> Evaluated {
        if !d.complete || !self.improve {
            return self.costed(d);
        }
        self.improve_memoised(&d.route)
    }

    /// A decoded route evaluated as [`evaluate_route`](Self::evaluate_route) does, the
    /// route borrowed (copied only where the result needs it).
    pub(crate) fn evaluate_route_ref(&self, d: &Decoded) -> Evaluated {
        if !d.complete || !self.improve {
            return self.costed(d.clone());
        }
        self.improve_memoised(&d.route)
    }

    /// The improvement step of a complete route and its cost, through the memo (looked up
    /// with this thread's key buffer; a key is allocated only when stored).
    fn improve_memoised(&self, route: &[usize]) -> Evaluated {
        let hit = MEMO_KEY.with(|k| {
            let mut key = k.borrow_mut();
            key.clear();
            key.extend(route.iter().map(|&v| v as u32));
            self.memo
                .lock()
                .ok()
                .and_then(|m| m.get(key.as_slice()).cloned())
        });
        if let Some(e) = hit {
            return e;
        }
        let improved_route = self.improve_route(route.to_vec());
        let (t, w) = self.time_weight(&improved_route);
        let improved = improved_route != route;
        let e = Evaluated {
            cost: self.cost_of(t, w),
            route: improved_route,
            time_s: t,
            weight: w,
            complete: true,
            improved,
        };
        if let Ok(mut m) = self.memo.lock() {
            if m.len() < 200_000 {
                m.insert(route.iter().map(|&v| v as u32).collect(), e.clone());
            }
        }
        e
    }

    /// Decodes and evaluates a priority vector.
    pub fn evaluate_priorities(&self, x: &[f64]) -> Evaluated {
        let d = crate::decode::with_scratch(|s| self.decode(x, self.decoder, s));
        self.evaluate_route(d)
    }
}
