//! Reading the quadratic tetrahedra of a gmsh MSH 2.2 ASCII file (`-format msh22`, written
//! with `Mesh.SaveAll` so that elements carry their elementary volume tag).

use std::collections::HashMap;
use std::path::Path;

/// The 10-node tetrahedra of a MSH file, nodes in the file's (gmsh's) order.
#[derive(Debug, Clone, Default)]
pub struct MshTets {
    pub points: Vec<[f64; 3]>,
    pub tets: Vec<[u32; 10]>,
    /// Elementary (CAD) volume of each tetrahedron.
    pub volumes: Vec<i32>,
}

/// gmsh's element type number of the 10-node tetrahedron.
const MSH_TET10: u32 = 11;

pub fn read(path: &Path) -> Result<MshTets, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The 10-node tetrahedra of MSH 2.2 ASCII text. Errors are one line (without the file, which
/// [`read`] adds).
pub fn parse(text: &str) -> Result<MshTets, String> {
    let mut lines = text.lines();
    let mut ids: HashMap<u64, u32> = HashMap::new();
    let mut out = MshTets::default();
    let num = |s: Option<&str>, what: &str| -> Result<f64, String> {
        s.ok_or_else(|| format!("truncated {what}"))?
            .parse::<f64>()
            .map_err(|_| format!("bad number in {what}"))
    };
    // Counts and ids are whole numbers; read as floats, 1e300 would saturate to usize::MAX.
    let count = |s: Option<&str>, what: &str| -> Result<usize, String> {
        let s = s.ok_or_else(|| format!("truncated {what}"))?.trim();
        s.parse::<usize>().map_err(|_| {
            format!(
                "expected the number of entries of {what}, found '{}'",
                s.escape_debug()
            )
        })
    };
    while let Some(line) = lines.next() {
        match line.trim() {
            "$MeshFormat" => {
                let v = lines.next().unwrap_or("");
                let mut f = v.split_whitespace();
                if f.next() != Some("2.2") || f.next() != Some("0") {
                    return Err(format!(
                        "expected MSH 2.2 ASCII, found format line '{}'",
                        v.escape_debug()
                    ));
                }
            }
            "$Nodes" => {
                let n = count(lines.next(), "$Nodes")?;
                // A node takes a line of at least 8 bytes: the count cannot reserve more.
                out.points.reserve(n.min(text.len() / 8));
                for _ in 0..n {
                    let l = lines.next().ok_or("truncated $Nodes")?;
                    let mut f = l.split_whitespace();
                    let id = f
                        .next()
                        .and_then(|x| x.parse::<u64>().ok())
                        .ok_or_else(|| {
                            format!("expected a node id, found '{}'", l.escape_debug())
                        })?;
                    let p = [
                        num(f.next(), "node")?,
                        num(f.next(), "node")?,
                        num(f.next(), "node")?,
                    ];
                    let index = u32::try_from(out.points.len())
                        .map_err(|_| "more than 2^32 nodes".to_string())?;
                    if ids.insert(id, index).is_some() {
                        return Err(format!("node {id} is defined twice"));
                    }
                    out.points.push(p);
                }
            }
            "$Elements" => {
                let n = count(lines.next(), "$Elements")?;
                for _ in 0..n {
                    let l = lines.next().ok_or("truncated $Elements")?;
                    let f: Vec<u64> = l
                        .split_whitespace()
                        .map(|x| x.parse::<u64>().map_err(|_| "bad element line".to_string()))
                        .collect::<Result<_, _>>()?;
                    if f.len() < 3 || f[1] != u64::from(MSH_TET10) {
                        continue;
                    }
                    let malformed =
                        || format!("malformed 10-node tetrahedron '{}'", l.escape_debug());
                    // The tag count is the file's: checked, not trusted, before slicing by it.
                    let ntags = usize::try_from(f[2]).map_err(|_| malformed())?;
                    let nodes = f
                        .get(3..)
                        .and_then(|r| r.get(ntags..))
                        .ok_or_else(malformed)?;
                    if nodes.len() != 10 || ntags < 2 {
                        return Err(malformed());
                    }
                    let mut t = [0u32; 10];
                    for (k, id) in nodes.iter().enumerate() {
                        t[k] = *ids
                            .get(id)
                            .ok_or_else(|| format!("element refers to missing node {id}"))?;
                    }
                    let volume = i32::try_from(f[4]).map_err(|_| {
                        format!(
                            "expected an elementary volume tag below 2^31, found {}",
                            f[4]
                        )
                    })?;
                    out.tets.push(t);
                    out.volumes.push(volume);
                }
            }
            _ => {}
        }
    }
    if out.tets.is_empty() {
        return Err("no 10-node tetrahedra (was the mesh generated with order 2?)".into());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn reads_a_tet10() {
        let text = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n10\n\
            1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 .5 0 0\n6 .5 .5 0\n7 0 .5 0\n8 0 0 .5\n9 0 .5 .5\n10 .5 0 .5\n$EndNodes\n\
            $Elements\n2\n1 15 2 0 1 1\n2 11 2 0 7 1 2 3 4 5 6 7 8 9 10\n$EndElements\n";
        let m = super::parse(text).unwrap();
        assert_eq!(m.tets, vec![[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]]);
        assert_eq!(m.volumes, vec![7]);
        assert_eq!(m.points[5], [0.5, 0.5, 0.0]);
    }

    fn error(text: &str) -> String {
        let e = super::parse(text).unwrap_err();
        assert!(!e.contains('\n'), "one line: {e}");
        e
    }

    /// Found by fuzzing (the element line `890 11 4 8 19` of a mutated box mesh): a tag count
    /// beyond the line sliced out of bounds, a panic.
    #[test]
    fn a_tag_count_past_the_end_of_the_line_is_refused() {
        assert_eq!(
            error("$Elements\n1\n 890 11 4 8 19\n$EndElements\n"),
            "malformed 10-node tetrahedron ' 890 11 4 8 19'"
        );
        assert_eq!(
            error("$Elements\n1\n1 11 5\n$EndElements\n"),
            "malformed 10-node tetrahedron '1 11 5'"
        );
        assert_eq!(
            error("$Elements\n1\n1 11 18446744073709551615 0\n"),
            "malformed 10-node tetrahedron '1 11 18446744073709551615 0'"
        );
    }

    /// A node count was read as a float and reserved, so `1e300` asked for usize::MAX points
    /// (a panic) and a large integer for terabytes.
    #[test]
    fn a_node_count_is_a_whole_number_and_reserves_no_more_than_the_text_holds() {
        assert_eq!(
            error("$Nodes\n1e300\n"),
            "expected the number of entries of $Nodes, found '1e300'"
        );
        assert_eq!(
            error("$Nodes\n99999999999999\n1 0 0 0\n"),
            "truncated $Nodes"
        );
    }

    #[test]
    fn a_node_defined_twice_is_refused() {
        assert_eq!(
            error("$Nodes\n2\n1 0 0 0\n1 1 0 0\n"),
            "node 1 is defined twice"
        );
    }
}
