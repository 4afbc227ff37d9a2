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

pub fn parse(text: &str) -> Result<MshTets, String> {
    let mut lines = text.lines();
    let mut ids: HashMap<u64, u32> = HashMap::new();
    let mut out = MshTets::default();
    let num = |s: Option<&str>, what: &str| -> Result<f64, String> {
        s.ok_or_else(|| format!("truncated {what}"))?
            .parse::<f64>()
            .map_err(|_| format!("bad number in {what}"))
    };
    while let Some(line) = lines.next() {
        match line.trim() {
            "$MeshFormat" => {
                let v = lines.next().unwrap_or("");
                let mut f = v.split_whitespace();
                if f.next() != Some("2.2") || f.next() != Some("0") {
                    return Err(format!("expected MSH 2.2 ASCII, found format line '{v}'"));
                }
            }
            "$Nodes" => {
                let n = num(lines.next(), "$Nodes")? as usize;
                out.points.reserve(n);
                for _ in 0..n {
                    let l = lines.next().ok_or("truncated $Nodes")?;
                    let mut f = l.split_whitespace();
                    let id = num(f.next(), "node")? as u64;
                    let p = [
                        num(f.next(), "node")?,
                        num(f.next(), "node")?,
                        num(f.next(), "node")?,
                    ];
                    ids.insert(id, out.points.len() as u32);
                    out.points.push(p);
                }
            }
            "$Elements" => {
                let n = num(lines.next(), "$Elements")? as usize;
                for _ in 0..n {
                    let l = lines.next().ok_or("truncated $Elements")?;
                    let f: Vec<u64> = l
                        .split_whitespace()
                        .map(|x| x.parse::<u64>().map_err(|_| "bad element line".to_string()))
                        .collect::<Result<_, _>>()?;
                    if f.len() < 3 || f[1] as u32 != MSH_TET10 {
                        continue;
                    }
                    let ntags = f[2] as usize;
                    let nodes = &f[3 + ntags..];
                    if nodes.len() != 10 || ntags < 2 {
                        return Err(format!("malformed 10-node tetrahedron '{l}'"));
                    }
                    let mut t = [0u32; 10];
                    for (k, id) in nodes.iter().enumerate() {
                        t[k] = *ids
                            .get(id)
                            .ok_or_else(|| format!("element refers to missing node {id}"))?;
                    }
                    out.tets.push(t);
                    out.volumes.push(f[4] as i32);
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
}
