//! The DOF map of the monolithic system: one P2 velocity field (three components) over the
//! nodes of the fluid and, when the wall is flexible, the wall — so the interface nodes carry
//! one shared velocity — and P1 pressure on the fluid's vertices. Unknowns are numbered in two
//! blocks, velocity first (node-major, components interleaved), then pressure: the saddle-point
//! structure a block preconditioner needs.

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
    /// (pressure), in mesh-node order.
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
}
