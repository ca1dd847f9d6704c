//! A coarse occupancy grid over the arena and an A* search on it, for legs whose straight
//! line is blocked. The search's cell path is only a corridor: the planner pulls it into a
//! few straight segments checked against the exact solids.

use super::solids::Solids;
use glam::Vec3;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Most cells a grid may have; coarser cells are used for larger arenas.
const MAX_CELLS: f32 = 1_000_000.0;

/// Free space of the arena sampled on a regular grid.
pub struct Grid {
    origin: Vec3,
    cell_m: f32,
    dims: [usize; 3],
    free: Vec<bool>,
}

impl Grid {
    /// The grid over the box `lo`..`hi` (m) with cells of about `cell_m`, a cell being free
    /// when its centre is at least `clearance_m` plus half a cell diagonal from every solid:
    /// then the straight step between two free neighbours keeps `clearance_m` too.
    pub fn build(solids: &Solids, lo: Vec3, hi: Vec3, clearance_m: f32, cell_m: f32) -> Self {
        let size = (hi - lo).max(Vec3::splat(1e-3));
        let cell_m = cell_m.max((size.x * size.y * size.z / MAX_CELLS).cbrt());
        let clearance_m = clearance_m + cell_m * 3f32.sqrt() / 2.0;
        let n = |d: f32| ((d / cell_m).floor() as usize + 1).max(1);
        let dims = [n(size.x), n(size.y), n(size.z)];
        let mut free = vec![true; dims[0] * dims[1] * dims[2]];
        let mut grid = Self {
            origin: lo,
            cell_m,
            dims,
            free: Vec::new(),
        };
        solids.each_grown(clearance_m, |blo, bhi, inside| {
            let (a, b) = (grid.index3(blo), grid.index3(bhi));
            for z in a[2]..=b[2] {
                for y in a[1]..=b[1] {
                    for x in a[0]..=b[0] {
                        let i = grid.flat([x, y, z]);
                        if free[i] && inside(grid.center([x, y, z])) {
                            free[i] = false;
                        }
                    }
                }
            }
        });
        grid.free = free;
        grid
    }

    fn index3(&self, p: Vec3) -> [usize; 3] {
        let l = ((p - self.origin) / self.cell_m).round();
        let c = |v: f32, d: usize| (v.max(0.0) as usize).min(d - 1);
        [
            c(l.x, self.dims[0]),
            c(l.y, self.dims[1]),
            c(l.z, self.dims[2]),
        ]
    }

    fn flat(&self, [x, y, z]: [usize; 3]) -> usize {
        (z * self.dims[1] + y) * self.dims[0] + x
    }

    fn unflat(&self, i: usize) -> [usize; 3] {
        let x = i % self.dims[0];
        let y = (i / self.dims[0]) % self.dims[1];
        [x, y, i / (self.dims[0] * self.dims[1])]
    }

    fn center(&self, [x, y, z]: [usize; 3]) -> Vec3 {
        self.origin + Vec3::new(x as f32, y as f32, z as f32) * self.cell_m
    }

    /// The free cell nearest `p` within two cells, by a deterministic scan.
    fn nearest_free(&self, p: Vec3) -> Option<usize> {
        let c = self.index3(p);
        let mut best: Option<(f32, usize)> = None;
        for dz in -2i64..=2 {
            for dy in -2i64..=2 {
                for dx in -2i64..=2 {
                    let q = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                    if (0..3).any(|k| q[k] < 0 || q[k] >= self.dims[k] as i64) {
                        continue;
                    }
                    let q = [q[0] as usize, q[1] as usize, q[2] as usize];
                    let i = self.flat(q);
                    if !self.free[i] {
                        continue;
                    }
                    let d = self.center(q).distance_squared(p);
                    if best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, i));
                    }
                }
            }
        }
        best.map(|(_, i)| i)
    }

    /// Cell centres of a shortest 26-connected path of free cells from near `a` to near `b`,
    /// or `None` when none connects them. Deterministic: ties break on the cell index.
    pub fn search(&self, a: Vec3, b: Vec3) -> Option<Vec<Vec3>> {
        let (start, goal) = (self.nearest_free(a)?, self.nearest_free(b)?);
        let goal_p = self.center(self.unflat(goal));
        let mut g = vec![f32::INFINITY; self.free.len()];
        let mut came = vec![u32::MAX; self.free.len()];
        let mut heap = BinaryHeap::new();
        g[start] = 0.0;
        heap.push((Reverse(0u32), Reverse(start as u32)));
        let mut steps = Vec::with_capacity(26);
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    if (dx, dy, dz) != (0, 0, 0) {
                        let len = ((dx * dx + dy * dy + dz * dz) as f32).sqrt() * self.cell_m;
                        steps.push(([dx, dy, dz], len));
                    }
                }
            }
        }
        while let Some((Reverse(f_bits), Reverse(i))) = heap.pop() {
            let i = i as usize;
            if i == goal {
                let mut path = vec![self.center(self.unflat(i))];
                let mut k = i;
                while came[k] != u32::MAX {
                    k = came[k] as usize;
                    path.push(self.center(self.unflat(k)));
                }
                path.reverse();
                return Some(path);
            }
            let c = self.unflat(i);
            let here = self.center(c);
            if f32::from_bits(f_bits) > g[i] + here.distance(goal_p) + 1e-3 {
                continue; // a stale entry
            }
            for (d, len) in &steps {
                let q = [c[0] as i64 + d[0], c[1] as i64 + d[1], c[2] as i64 + d[2]];
                if (0..3).any(|k| q[k] < 0 || q[k] >= self.dims[k] as i64) {
                    continue;
                }
                let q = [q[0] as usize, q[1] as usize, q[2] as usize];
                let j = self.flat(q);
                if !self.free[j] {
                    continue;
                }
                let cand = g[i] + len;
                if cand < g[j] {
                    g[j] = cand;
                    came[j] = i as u32;
                    let f = cand + self.center(q).distance(goal_p);
                    heap.push((Reverse(f.to_bits()), Reverse(j as u32)));
                }
            }
        }
        None
    }
}
