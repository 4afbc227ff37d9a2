//! The DOF map of the monolithic system: one P2 velocity field (three components) over the
//! nodes of the fluid and, when the wall is flexible, the wall — so the interface nodes carry
//! one shared velocity — and P1 pressure on the fluid's vertices. Unknowns are numbered in two
//! blocks, velocity first (node-major, components interleaved), then pressure: the saddle-point
//! structure a block preconditioner needs. Within each block the nodes are in reverse
//! Cuthill–McKee order of the mesh's node graph (as deal.II renumbers before building the
//! matrix): neighbours get nearby numbers, so the matrix is banded, sparse products and
//! triangular solves stay in cache, ILU(0) is a better preconditioner, and contiguous ranges of
//! unknowns are compact pieces of the domain (block-Jacobi blocks).

use pipeline::mesh::Region;

/// Marks a mesh node that carries no unknown of a field.
pub const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
pub struct DofMap {
    /// Velocity node index of each mesh node, or [`NONE`].
    pub velocity_node: Vec<u32>,
    pub n_velocity_nodes: usize,
    /// Pressure index of each mesh node (fluid vertices), or [`NONE`].
    pub pressure_node: Vec<u32>,
    pub n_pressure: usize,
    /// Which regions carry velocity.
    pub regions: Vec<Region>,
}

impl DofMap {
    /// Number the unknowns of the elements in `regions` (velocity) and of the fluid's vertices
    /// (pressure): velocity nodes in reverse Cuthill–McKee order, pressure vertices in the
    /// order of their velocity nodes. Deterministic: a function of the mesh alone.
    pub fn new(
        n_points: usize,
        tets: &[[u32; 10]],
        tet_regions: &[Region],
        regions: &[Region],
    ) -> DofMap {
        let mut velocity_node = vec![NONE; n_points];
        let mut pressure_node = vec![NONE; n_points];
        let (mut nv, mut np) = (0u32, 0u32);
        for (t, r) in tets.iter().zip(tet_regions) {
            if regions.contains(r) {
                for &n in t {
                    if velocity_node[n as usize] == NONE {
                        velocity_node[n as usize] = nv;
                        nv += 1;
                    }
                }
            }
            if *r == Region::Fluid {
                for &n in &t[..4] {
                    if pressure_node[n as usize] == NONE {
                        pressure_node[n as usize] = np;
                        np += 1;
                    }
                }
            }
        }
        let order = reverse_cuthill_mckee(&velocity_node, nv as usize, tets, tet_regions, regions);
        // order[k] = old velocity index of the node numbered k.
        let mut renumber = vec![0u32; nv as usize];
        for (k, &old) in order.iter().enumerate() {
            renumber[old as usize] = k as u32;
        }
        for v in velocity_node.iter_mut().filter(|v| **v != NONE) {
            *v = renumber[*v as usize];
        }
        // Pressure vertices follow their velocity nodes (all fluid vertices carry velocity in
        // a fluid solve; any that do not keep their relative order after those that do).
        let mut vertices: Vec<u32> = (0..n_points as u32)
            .filter(|&n| pressure_node[n as usize] != NONE)
            .collect();
        vertices.sort_by_key(|&n| (velocity_node[n as usize], pressure_node[n as usize]));
        for (k, &n) in vertices.iter().enumerate() {
            pressure_node[n as usize] = k as u32;
        }
        DofMap {
            velocity_node,
            n_velocity_nodes: nv as usize,
            pressure_node,
            n_pressure: np as usize,
            regions: regions.to_vec(),
        }
    }

    /// Velocity unknowns: the size of the first block.
    pub fn n_velocity(&self) -> usize {
        3 * self.n_velocity_nodes
    }

    pub fn n_dofs(&self) -> usize {
        self.n_velocity() + self.n_pressure
    }

    /// Global index of velocity component `c` at mesh node `node`.
    pub fn velocity_dof(&self, node: u32, c: usize) -> Option<usize> {
        let v = self.velocity_node[node as usize];
        (v != NONE).then(|| 3 * v as usize + c)
    }

    /// Global index of the pressure at mesh node `node` (after the velocity block).
    pub fn pressure_dof(&self, node: u32) -> Option<usize> {
        let p = self.pressure_node[node as usize];
        (p != NONE).then(|| self.n_velocity() + p as usize)
    }

    /// The element's unknowns in local order: velocity (node-major, 3 components per node),
    /// then, for a fluid element, the 4 vertex pressures.
    pub fn element_dofs(&self, tet: &[u32; 10], region: Region, out: &mut Vec<usize>) {
        out.clear();
        if !self.regions.contains(&region) {
            return;
        }
        for &n in tet {
            for c in 0..3 {
                out.push(self.velocity_dof(n, c).expect("node of a velocity element"));
            }
        }
        if region == Region::Fluid {
            for &n in &tet[..4] {
                out.push(self.pressure_dof(n).expect("fluid vertex"));
            }
        }
    }
}

/// Reverse Cuthill–McKee order of the velocity nodes (indices `velocity_node`, `n` of them)
/// coupled by the elements of `regions`: breadth-first from a pseudo-peripheral node of each
/// connected component, neighbours by increasing degree, then reversed.
fn reverse_cuthill_mckee(
    velocity_node: &[u32],
    n: usize,
    tets: &[[u32; 10]],
    tet_regions: &[Region],
    regions: &[Region],
) -> Vec<u32> {
    // The node graph in CSR: each element couples all its nodes.
    let elems: Vec<[u32; 10]> = tets
        .iter()
        .zip(tet_regions)
        .filter(|(_, r)| regions.contains(r))
        .map(|(t, _)| t.map(|m| velocity_node[m as usize]))
        .collect();
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &elems {
        for &a in t {
            adj[a as usize].extend(t.iter().filter(|&&b| b != a));
        }
    }
    for a in adj.iter_mut() {
        a.sort_unstable();
        a.dedup();
    }
    let degree = |v: u32| adj[v as usize].len();
    // Breadth-first search from `root` over the nodes not yet `visited`, neighbours by
    // increasing degree: fills `out` in visiting order and `level` (reset by the caller).
    let bfs = |root: u32, visited: &[bool], level: &mut [u32], out: &mut Vec<u32>| {
        out.clear();
        out.push(root);
        level[root as usize] = 0;
        let (mut head, mut nbrs) = (0, Vec::new());
        while head < out.len() {
            let v = out[head];
            head += 1;
            nbrs.clear();
            nbrs.extend(
                adj[v as usize]
                    .iter()
                    .copied()
                    .filter(|&u| !visited[u as usize] && level[u as usize] == u32::MAX),
            );
            nbrs.sort_by_key(|&u| (degree(u), u));
            for &u in &nbrs {
                level[u as usize] = level[v as usize] + 1;
                out.push(u);
            }
        }
    };
    let mut level = vec![u32::MAX; n];
    let mut visited = vec![false; n];
    let mut order = Vec::with_capacity(n);
    let mut component = Vec::new();
    for start in 0..n as u32 {
        if visited[start as usize] {
            continue;
        }
        // Pseudo-peripheral root (George–Liu): move to a least-degree node of the last level
        // while that deepens the search.
        let mut root = start;
        let mut depth = None;
        loop {
            bfs(root, &visited, &mut level, &mut component);
            let d = level[*component.last().expect("root") as usize];
            let far = component
                .iter()
                .copied()
                .filter(|&v| level[v as usize] == d)
                .min_by_key(|&v| (degree(v), v))
                .expect("a last level");
            for &v in &component {
                level[v as usize] = u32::MAX;
            }
            if depth.is_some_and(|p| d <= p) {
                break;
            }
            depth = Some(d);
            root = far;
        }
        // The last search that deepened started from `root`'s predecessor; searching again
        // from the final root is as good (same depth) and simpler.
        bfs(root, &visited, &mut level, &mut component);
        for &v in &component {
            visited[v as usize] = true;
            level[v as usize] = u32::MAX;
        }
        order.extend(component.iter().copied());
    }
    order.reverse();
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interface_nodes_share_one_velocity() {
        // Two tetrahedra sharing the face (1, 2, 3): one fluid, one wall.
        let tets = [
            [0, 1, 2, 3, 4, 5, 6, 7, 8, 9],
            [10, 1, 2, 3, 11, 5, 12, 13, 14, 15],
        ];
        let regions = [Region::Fluid, Region::Wall];
        let fsi = DofMap::new(16, &tets, &regions, &[Region::Fluid, Region::Wall]);
        assert_eq!(fsi.n_velocity_nodes, 16);
        assert_eq!(fsi.n_pressure, 4);
        let rigid = DofMap::new(16, &tets, &regions, &[Region::Fluid]);
        assert_eq!(rigid.n_velocity_nodes, 10);
        let mut d = vec![];
        fsi.element_dofs(&tets[0], Region::Fluid, &mut d);
        assert_eq!(d.len(), 34);
        let mut w = vec![];
        fsi.element_dofs(&tets[1], Region::Wall, &mut w);
        assert_eq!(w.len(), 30);
        // The shared vertex 1 has the same velocity unknowns seen from both elements.
        assert_eq!(&d[3..6], &w[3..6]);
        assert!(d[30..].iter().all(|&p| p >= fsi.n_velocity()));
    }

    /// The numbering is a permutation of each block, deterministic, and banded: on the cube
    /// (13 × 13 × 13 P2 nodes) the nodes an element couples are within three planes' worth of
    /// numbers, and closer than first-touch numbering puts them even in the cube's lexicographic
    /// element order.
    #[test]
    fn reverse_cuthill_mckee_numbering_is_a_banded_permutation() {
        let mesh = crate::cube::unit_cube(6);
        let regions = vec![Region::Fluid; mesh.tets.len()];
        let dofs = DofMap::new(mesh.points.len(), &mesh.tets, &regions, &[Region::Fluid]);
        let again = DofMap::new(mesh.points.len(), &mesh.tets, &regions, &[Region::Fluid]);
        assert_eq!(dofs.velocity_node, again.velocity_node);
        assert_eq!(dofs.pressure_node, again.pressure_node);
        let mut v: Vec<u32> = dofs.velocity_node.clone();
        v.sort_unstable();
        assert!(v.iter().enumerate().all(|(i, &n)| n as usize == i));
        let mut p: Vec<u32> = dofs
            .pressure_node
            .iter()
            .copied()
            .filter(|&n| n != NONE)
            .collect();
        p.sort_unstable();
        assert!(p.iter().enumerate().all(|(i, &n)| n as usize == i) && p.len() == dofs.n_pressure);
        let bandwidth = |number: &dyn Fn(u32) -> u32| {
            mesh.tets
                .iter()
                .map(|t| {
                    let n = t.map(number);
                    n.iter().max().unwrap() - n.iter().min().unwrap()
                })
                .max()
                .unwrap()
        };
        let rcm = bandwidth(&|m| dofs.velocity_node[m as usize]);
        // First touch in element order: the numbering before renumbering.
        let mut first = vec![NONE; mesh.points.len()];
        let mut next = 0;
        for t in &mesh.tets {
            for &m in t {
                if first[m as usize] == NONE {
                    first[m as usize] = next;
                    next += 1;
                }
            }
        }
        let touch = bandwidth(&|m| first[m as usize]);
        assert!(
            rcm < touch && rcm < 3 * 13 * 13,
            "bandwidth {rcm} (RCM) vs {touch} (first touch)"
        );
    }
}
