//! Route improvement: insert, drop and swap waypoints, and 2-opt on the order, accepting a
//! move whenever it lowers the objective's cost (first improvement). Used by all four
//! metaheuristics when `improve` is on (the default); off reproduces the thesis as written.

use crate::context::TarContext;

impl TarContext<'_> {
    fn valid_len(&self, route_len: usize) -> bool {
        // A closed tour is either [S] or has at least two waypoints between its ends.
        !self.closed || route_len == 1 || route_len >= 4
    }

    /// Improves a feasible route until no move lowers its cost (bounded passes).
    pub fn improve_route(&self, mut r: Vec<usize>) -> Vec<usize> {
        if r.len() < 2 && !self.closed {
            return r;
        }
        let (mut t, mut w) = self.time_weight(&r);
        let mut cost = self.cost_of(t, w);
        let mut on_route = vec![false; self.n];
        for &v in &r {
            on_route[v] = true;
        }
        let budget = self.budget * (1.0 + 1e-12);
        let limit = 8 * self.n + 16;
        let mut improvements = 0;
        'outer: while improvements < limit {
            let m = r.len();
            // 2-opt: reverse r[i..=j].
            for i in 1..m.saturating_sub(1) {
                for j in i + 1..m - 1 {
                    let (a, b, c, d) = (r[i - 1], r[i], r[j], r[j + 1]);
                    let (Some(e1), Some(e2)) = (self.edge(a, c), self.edge(b, d)) else {
                        continue;
                    };
                    let (Some(o1), Some(o2)) = (self.edge(a, b), self.edge(c, d)) else {
                        continue;
                    };
                    let nt = t + self.edge_time[e1] + self.edge_time[e2]
                        - self.edge_time[o1]
                        - self.edge_time[o2];
                    let nw = w + self.edge_weight[e1] + self.edge_weight[e2]
                        - self.edge_weight[o1]
                        - self.edge_weight[o2];
                    let nc = self.cost_of(nt, nw);
                    if nt <= budget && nc < cost - 1e-12 {
                        r[i..=j].reverse();
                        (t, w, cost) = (nt, nw, nc);
                        improvements += 1;
                        continue 'outer;
                    }
                }
            }
            // Insert the off-route waypoint that lowers the cost most per second it costs
            // (best ratio over all positions: the classic orienteering insertion).
            let mut best_ins: Option<(usize, usize, f64, f64, f64, f64)> = None;
            if self.valid_len(m + 1) {
                for i in 0..m.saturating_sub(1) {
                    let (a, b) = (r[i], r[i + 1]);
                    let Some(o) = self.edge(a, b) else { continue };
                    for &(v, e1) in &self.adjacency[a] {
                        if on_route[v] {
                            continue;
                        }
                        let Some(e2) = self.edge(v, b) else { continue };
                        let dt = self.edge_time[e1] + self.edge_time[e2] + self.node_time[v]
                            - self.edge_time[o];
                        let nt = t + dt;
                        if nt > budget {
                            continue;
                        }
                        let nw =
                            w + self.edge_weight[e1] + self.edge_weight[e2] + self.node_weight[v]
                                - self.edge_weight[o];
                        let nc = self.cost_of(nt, nw);
                        if nc < cost - 1e-12 {
                            let ratio = (cost - nc) / dt.max(1e-9);
                            if best_ins.is_none_or(|bi| ratio > bi.5) {
                                best_ins = Some((i, v, nt, nw, nc, ratio));
                            }
                        }
                    }
                }
            }
            if let Some((i, v, nt, nw, nc, _)) = best_ins {
                r.insert(i + 1, v);
                on_route[v] = true;
                (t, w, cost) = (nt, nw, nc);
                improvements += 1;
                continue 'outer;
            }
            // Closed tour [S]: open it with a triangle S–u–v–S.
            if self.closed && m == 1 {
                let s = r[0];
                for &(u, e1) in &self.adjacency[s] {
                    for &(v, e2) in &self.adjacency[u] {
                        if v == s {
                            continue;
                        }
                        let Some(e3) = self.edge(v, s) else { continue };
                        let nt = t
                            + self.edge_time[e1]
                            + self.edge_time[e2]
                            + self.edge_time[e3]
                            + self.node_time[u]
                            + self.node_time[v];
                        let nw = w
                            + self.edge_weight[e1]
                            + self.edge_weight[e2]
                            + self.edge_weight[e3]
                            + self.node_weight[u]
                            + self.node_weight[v];
                        let nc = self.cost_of(nt, nw);
                        if nt <= budget && nc < cost - 1e-12 {
                            r = vec![s, u, v, s];
                            on_route[u] = true;
                            on_route[v] = true;
                            (t, w, cost) = (nt, nw, nc);
                            improvements += 1;
                            continue 'outer;
                        }
                    }
                }
            }
            for i in 1..m.saturating_sub(1) {
                let (a, x, b) = (r[i - 1], r[i], r[i + 1]);
                let (Some(o1), Some(o2)) = (self.edge(a, x), self.edge(x, b)) else {
                    continue;
                };
                let base_t = t - self.edge_time[o1] - self.edge_time[o2] - self.node_time[x];
                let base_w = w - self.edge_weight[o1] - self.edge_weight[o2] - self.node_weight[x];
                // Drop x.
                if let Some(e) = self.edge(a, b) {
                    if self.valid_len(m - 1) && a != b {
                        let (nt, nw) = (base_t + self.edge_time[e], base_w + self.edge_weight[e]);
                        let nc = self.cost_of(nt, nw);
                        if nt <= budget && nc < cost - 1e-12 {
                            r.remove(i);
                            on_route[x] = false;
                            (t, w, cost) = (nt, nw, nc);
                            improvements += 1;
                            continue 'outer;
                        }
                    }
                }
                // Swap x for an off-route waypoint.
                for &(v, e1) in &self.adjacency[a] {
                    if on_route[v] {
                        continue;
                    }
                    let Some(e2) = self.edge(v, b) else { continue };
                    let nt = base_t + self.edge_time[e1] + self.edge_time[e2] + self.node_time[v];
                    let nw =
                        base_w + self.edge_weight[e1] + self.edge_weight[e2] + self.node_weight[v];
                    let nc = self.cost_of(nt, nw);
                    if nt <= budget && nc < cost - 1e-12 {
                        r[i] = v;
                        on_route[x] = false;
                        on_route[v] = true;
                        (t, w, cost) = (nt, nw, nc);
                        improvements += 1;
                        continue 'outer;
                    }
                }
            }
            break;
        }
        r
    }
}
