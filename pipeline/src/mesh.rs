//! The tagged mesh: quadratic (10-node) tetrahedra over the fluid and wall regions, and the
//! quadratic (6-node) boundary and interface triangles with their surface tags.
//!
//! Node order is VTK's throughout (`VTK_QUADRATIC_TETRA`, `VTK_QUADRATIC_TRIANGLE`): vertices
//! first, then edge nodes on the edges of [`TET10_EDGES`] / [`TRI6_EDGES`]. The edge nodes are
//! the geometry's: placed on the curved surfaces by the mesher, so the element map is quadratic
//! (isoparametric P2), and the solver's P2 velocity nodes are these nodes. The shape functions
//! of that map and the measures of the curved elements (volumes, areas, Jacobian ratios) are
//! the finite element's: `fem::shape` and `fem::measure`.

pub type Point = [f64; 3];

/// Local vertex pairs of the six edge nodes 4..10 of a 10-node tetrahedron (VTK order).
pub const TET10_EDGES: [(usize, usize); 6] = [(0, 1), (1, 2), (0, 2), (0, 3), (1, 3), (2, 3)];

/// Local vertex pairs of the three edge nodes 3..6 of a 6-node triangle (VTK order).
pub const TRI6_EDGES: [(usize, usize); 3] = [(0, 1), (1, 2), (2, 0)];

/// The four faces of a positively oriented tetrahedron, each with its vertices ordered so that
/// the right-hand normal points out of the element.
pub const TET_FACES: [[usize; 3]; 4] = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];

/// Volume regions, with the ids written in the `region` cell array.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Region {
    Fluid = 1,
    Wall = 2,
}

impl Region {
    pub const ALL: [Region; 2] = [Region::Fluid, Region::Wall];

    pub fn id(self) -> i32 {
        self as i32
    }

    pub fn name(self) -> &'static str {
        match self {
            Region::Fluid => "fluid",
            Region::Wall => "wall",
        }
    }

    pub fn from_id(id: i32) -> Option<Region> {
        Region::ALL.into_iter().find(|r| r.id() == id)
    }
}

/// A surface tag: the id written in the boundary file's `tag` cell array. 1 is the fluid–wall
/// interface Γ ([`SurfaceTag::LUMEN`]), 2 the outside of the wall ([`SurfaceTag::OUTER`]); the
/// opening k of the geometry sidecar (its index in [`Sidecar::openings`], inlet first) is the
/// lumen's disk 100 + k ([`SurfaceTag::disk`]) and the wall's end ring around it 200 + k
/// ([`SurfaceTag::ring`]). Names belong to the sidecar, which orders the openings:
/// [`Sidecar::opening_tags`] and [`Sidecar::surface_name`].
///
/// [`Sidecar::openings`]: crate::sidecar::Sidecar::openings
/// [`Sidecar::opening_tags`]: crate::sidecar::Sidecar::opening_tags
/// [`Sidecar::surface_name`]: crate::sidecar::Sidecar::surface_name
///
/// ```
/// use pipeline::mesh::SurfaceTag;
///
/// assert_eq!((SurfaceTag::disk(2).id(), SurfaceTag::ring(2).id()), (102, 202));
/// assert_eq!(SurfaceTag::from_id(202), Some(SurfaceTag::ring(2)));
/// assert_eq!(SurfaceTag::ring(2).opening(), Some(2));
/// assert!(SurfaceTag::disk(0).is_disk() && !SurfaceTag::LUMEN.is_disk());
/// assert_eq!(SurfaceTag::from_id(12), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SurfaceTag(i32);

impl SurfaceTag {
    /// The fluid–wall interface Γ.
    pub const LUMEN: SurfaceTag = SurfaceTag(1);
    /// The outside of the wall.
    pub const OUTER: SurfaceTag = SurfaceTag(2);
    /// Openings a geometry may have: the disks' ids 100..200 and the rings' 200..300.
    pub const MAX_OPENINGS: usize = 100;
    const FIRST_DISK: i32 = 100;
    const FIRST_RING: i32 = 200;

    /// The lumen's disk at opening `k` (inlet first), id 100 + k.
    ///
    /// # Panics
    /// If `k` is not below [`SurfaceTag::MAX_OPENINGS`]; a sidecar with more openings is
    /// refused where it is read.
    pub fn disk(k: usize) -> SurfaceTag {
        assert!(k < Self::MAX_OPENINGS, "opening {k}: at most 100 openings");
        SurfaceTag(Self::FIRST_DISK + k as i32)
    }

    /// The wall's end ring around opening `k`, id 200 + k; panics as [`SurfaceTag::disk`].
    pub fn ring(k: usize) -> SurfaceTag {
        assert!(k < Self::MAX_OPENINGS, "opening {k}: at most 100 openings");
        SurfaceTag(Self::FIRST_RING + k as i32)
    }

    pub fn id(self) -> i32 {
        self.0
    }

    /// The tag of a boundary file's id: 1, 2, 100–199 or 200–299.
    pub fn from_id(id: i32) -> Option<SurfaceTag> {
        let tag = SurfaceTag(id);
        (tag == Self::LUMEN || tag == Self::OUTER || tag.opening().is_some()).then_some(tag)
    }

    /// The index of the opening this disk or ring is at.
    pub fn opening(self) -> Option<usize> {
        if self.is_disk() {
            Some((self.0 - Self::FIRST_DISK) as usize)
        } else if self.is_ring() {
            Some((self.0 - Self::FIRST_RING) as usize)
        } else {
            None
        }
    }

    /// Whether this is an opening's disk (a fluid face), not its ring.
    pub fn is_disk(self) -> bool {
        (Self::FIRST_DISK..Self::FIRST_DISK + Self::MAX_OPENINGS as i32).contains(&self.0)
    }

    /// Whether this is the wall's end ring at an opening.
    pub fn is_ring(self) -> bool {
        (Self::FIRST_RING..Self::FIRST_RING + Self::MAX_OPENINGS as i32).contains(&self.0)
    }
}

/// A conforming fluid/wall mesh with its boundary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TaggedMesh {
    pub points: Vec<Point>,
    /// 10-node tetrahedra, VTK order, positively oriented.
    pub tets: Vec<[u32; 10]>,
    pub regions: Vec<Region>,
    /// 6-node boundary and interface triangles, VTK order, normal out of `face_cells`' tet
    /// (for `lumen`: out of the fluid, into the wall).
    pub faces: Vec<[u32; 6]>,
    pub face_tags: Vec<SurfaceTag>,
    /// The tetrahedron each face belongs to: the fluid one for `lumen` faces.
    pub face_cells: Vec<u32>,
}

impl TaggedMesh {
    pub fn tet_nodes(&self, t: usize) -> [Point; 10] {
        self.tets[t].map(|i| self.points[i as usize])
    }

    pub fn face_nodes(&self, f: usize) -> [Point; 6] {
        self.faces[f].map(|i| self.points[i as usize])
    }

    pub fn count_region(&self, region: Region) -> usize {
        self.regions.iter().filter(|&&r| r == region).count()
    }

    pub fn count_tag(&self, tag: SurfaceTag) -> usize {
        self.face_tags.iter().filter(|&&t| t == tag).count()
    }

    /// The tetrahedra of `region` alone, with the faces they own; node numbers kept.
    pub fn region_only(&self, region: Region) -> TaggedMesh {
        let keep: Vec<usize> = (0..self.tets.len())
            .filter(|&t| self.regions[t] == region)
            .collect();
        let mut new_index = vec![u32::MAX; self.tets.len()];
        for (i, &t) in keep.iter().enumerate() {
            new_index[t] = i as u32;
        }
        let faces: Vec<usize> = (0..self.faces.len())
            .filter(|&f| new_index[self.face_cells[f] as usize] != u32::MAX)
            .collect();
        TaggedMesh {
            points: self.points.clone(),
            tets: keep.iter().map(|&t| self.tets[t]).collect(),
            regions: vec![region; keep.len()],
            faces: faces.iter().map(|&f| self.faces[f]).collect(),
            face_tags: faces.iter().map(|&f| self.face_tags[f]).collect(),
            face_cells: faces
                .iter()
                .map(|&f| new_index[self.face_cells[f] as usize])
                .collect(),
        }
    }
}

/// The same 10-node tetrahedron with vertices 1 and 2 swapped (and the edge nodes that follow
/// them): the orientation flips. Edges (0,1)(1,2)(0,2)(0,3)(1,3)(2,3) become
/// (0,2)(2,1)(0,1)(0,3)(2,3)(1,3).
pub fn tet10_flipped(t: [u32; 10]) -> [u32; 10] {
    [t[0], t[2], t[1], t[3], t[6], t[5], t[4], t[7], t[9], t[8]]
}
