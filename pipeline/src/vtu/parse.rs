//! Reading a VTU file without trusting it: the XML is read with quick-xml's event reader into a
//! small element tree (nesting bounded by [`MAX_DEPTH`]; only the predefined entities and
//! character references are expanded, a DOCTYPE is refused), and inline `ascii` and
//! uncompressed `binary` data arrays, the formats [`super::Grid::write`] and VTK write, are
//! decoded here, the base64 by the `base64` crate. vtkio's reader panics on malformed arrays and
//! sizes its buffers from the file's header, so the readers do not use it: here the values are
//! as many as the text holds, and the caller checks counts against the file size. Every error
//! is one line; text taken from the file is quoted with `{:?}` (or, inside quick-xml's and
//! base64's messages, has its line breaks replaced) so that a newline in it cannot break the
//! line.

/// Deeper than any VTU file (VTKFile, UnstructuredGrid, Piece, CellData, DataArray): a bound on
/// the scanner's stack that a file of nested tags cannot exhaust.
const MAX_DEPTH: usize = 16;

/// An XML element: name, attributes (values unescaped), text, children.
#[derive(Debug, Default)]
pub(super) struct Element {
    pub name: String,
    pub attributes: Vec<(String, String)>,
    pub text: String,
    pub children: Vec<Element>,
}

impl Element {
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    pub fn children_named<'s>(&'s self, name: &'s str) -> impl Iterator<Item = &'s Element> + 's {
        self.children.iter().filter(move |c| c.name == name)
    }

    /// The one child `name`; an error if there is none or more than one.
    pub fn only_child<'s>(&'s self, name: &'s str) -> Result<&'s Element, String> {
        let mut found = self.children_named(name);
        match (found.next(), found.next()) {
            (Some(c), None) => Ok(c),
            (None, _) => Err(format!("<{}> has no <{name}>", self.name)),
            (Some(_), Some(_)) => Err(format!(
                "<{}> has {} <{name}> elements, expected one",
                self.name,
                self.children_named(name).count()
            )),
        }
    }
}

/// A quick-xml error as one line: its messages may quote the file, newlines included.
fn one_line(e: impl std::fmt::Display) -> String {
    e.to_string()
        .chars()
        .map(|c| match c {
            '\n' | '\r' | '\t' => ' ',
            c if c.is_control() => '\u{fffd}',
            c => c,
        })
        .collect()
}

/// The root element of XML text, built from quick-xml's events. Only the five predefined
/// entities and character references are expanded; a DOCTYPE, which could declare others, is
/// refused.
pub(super) fn xml(text: &str) -> Result<Element, String> {
    use quick_xml::events::{BytesStart, Event};
    let mut reader = quick_xml::Reader::from_str(text);
    // End tags are matched against the stack below, with this module's messages.
    let config = reader.config_mut();
    config.check_end_names = false;
    config.allow_unmatched_ends = true;
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    let open = |start: &BytesStart, at: u64| -> Result<Element, String> {
        let name = start.name();
        let name = name.as_ref();
        if name.is_empty() || name.contains(['<', '=', '"', '\'']) {
            return Err(format!(
                "byte {at}: expected an element name, found {name:?}"
            ));
        }
        let mut element = Element {
            name: name.to_string(),
            ..Element::default()
        };
        for attribute in start.attributes() {
            let attribute =
                attribute.map_err(|e| format!("byte {at}: <{name}>: {}", one_line(e)))?;
            let key = attribute.key.as_ref();
            let value = quick_xml::escape::unescape(&attribute.value)
                .map_err(|e| format!("byte {at}: <{name}>: attribute {key}: {}", one_line(e)))?;
            element
                .attributes
                .push((key.to_string(), value.into_owned()));
        }
        Ok(element)
    };
    loop {
        let at = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| format!("byte {}: {}", reader.error_position(), one_line(e)))?;
        match event {
            Event::Start(start) => {
                if stack.len() >= MAX_DEPTH {
                    return Err(format!(
                        "byte {at}: elements nested deeper than {MAX_DEPTH}"
                    ));
                }
                stack.push(open(&start, at)?);
            }
            Event::Empty(start) => close(open(&start, at)?, &mut stack, &mut root, at)?,
            Event::End(end) => {
                let name = end.name();
                let name = name.as_ref();
                let Some(element) = stack.pop() else {
                    return Err(format!(
                        "byte {at}: closing tag </{name:?}> without an open element"
                    ));
                };
                if element.name != name {
                    return Err(format!(
                        "byte {at}: expected </{}>, found </{name:?}>",
                        element.name
                    ));
                }
                close(element, &mut stack, &mut root, at)?;
            }
            Event::Text(t) => match stack.last_mut() {
                Some(parent) => parent.text.push_str(&t),
                None if t.trim_ascii().is_empty() => {}
                None => return Err(format!("byte {at}: text outside the root element")),
            },
            Event::CData(t) => match stack.last_mut() {
                Some(parent) => parent.text.push_str(&t),
                None => return Err(format!("byte {at}: text outside the root element")),
            },
            Event::GeneralRef(r) => {
                let c = match r.resolve_char_ref() {
                    Ok(Some(c)) => c.to_string(),
                    Ok(None) => quick_xml::escape::resolve_predefined_entity(&r)
                        .ok_or_else(|| format!("byte {at}: unknown entity &{:?};", &*r))?
                        .to_string(),
                    Err(e) => return Err(format!("byte {at}: {}", one_line(e))),
                };
                match stack.last_mut() {
                    Some(parent) => parent.text.push_str(&c),
                    None => return Err(format!("byte {at}: text outside the root element")),
                }
            }
            Event::DocType(_) => {
                return Err(format!(
                    "byte {at}: a DOCTYPE declaration (its entities are not expanded)"
                ))
            }
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) => {}
            Event::Eof => break,
        }
    }
    if let Some(open) = stack.last() {
        return Err(format!("end of file inside <{}>", open.name));
    }
    root.ok_or_else(|| "no XML element".to_string())
}

/// Attach a finished element to its parent, or make it the root.
fn close(
    element: Element,
    stack: &mut [Element],
    root: &mut Option<Element>,
    at: u64,
) -> Result<(), String> {
    match stack.last_mut() {
        Some(parent) => parent.children.push(element),
        None if root.is_none() => *root = Some(element),
        None => return Err(format!("byte {at}: a second root element")),
    }
    Ok(())
}

/// The scalar types of VTK data arrays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    I64,
    U64,
    F32,
    F64,
}

impl Scalar {
    fn named(name: &str) -> Option<Scalar> {
        Some(match name {
            "Int8" => Scalar::I8,
            "UInt8" => Scalar::U8,
            "Int16" => Scalar::I16,
            "UInt16" => Scalar::U16,
            "Int32" => Scalar::I32,
            "UInt32" => Scalar::U32,
            "Int64" => Scalar::I64,
            "UInt64" => Scalar::U64,
            "Float32" => Scalar::F32,
            "Float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// The VTK name of the type.
    fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "Int8",
            Scalar::U8 => "UInt8",
            Scalar::I16 => "Int16",
            Scalar::U16 => "UInt16",
            Scalar::I32 => "Int32",
            Scalar::U32 => "UInt32",
            Scalar::I64 => "Int64",
            Scalar::U64 => "UInt64",
            Scalar::F32 => "Float32",
            Scalar::F64 => "Float64",
        }
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::I64 | Scalar::U64 | Scalar::F64 => 8,
        }
    }

    pub fn is_real(self) -> bool {
        matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// One value from `bytes` (exactly `size()` of them).
    fn decode(self, b: &[u8], big_endian: bool) -> f64 {
        let mut w = [0u8; 8];
        let n = self.size();
        w[..n].copy_from_slice(&b[..n]);
        if big_endian {
            w[..n].reverse();
        }
        match self {
            Scalar::I8 => i8::from_le_bytes([w[0]]) as f64,
            Scalar::U8 => w[0] as f64,
            Scalar::I16 => i16::from_le_bytes([w[0], w[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([w[0], w[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([w[0], w[1], w[2], w[3]]) as f64,
            Scalar::I64 => i64::from_le_bytes(w) as f64,
            Scalar::U64 => u64::from_le_bytes(w) as f64,
            Scalar::F64 => f64::from_le_bytes(w),
        }
    }

    /// The range of an integer type, to check ASCII values against.
    fn range(self) -> Option<(i128, i128)> {
        Some(match self {
            Scalar::I8 => (i8::MIN.into(), i8::MAX.into()),
            Scalar::U8 => (0, u8::MAX.into()),
            Scalar::I16 => (i16::MIN.into(), i16::MAX.into()),
            Scalar::U16 => (0, u16::MAX.into()),
            Scalar::I32 => (i32::MIN.into(), i32::MAX.into()),
            Scalar::U32 => (0, u32::MAX.into()),
            Scalar::I64 => (i64::MIN.into(), i64::MAX.into()),
            Scalar::U64 => (0, u64::MAX.into()),
            Scalar::F32 | Scalar::F64 => return None,
        })
    }
}

/// How binary arrays are laid out: the file's byte order and the size of the byte-count header.
#[derive(Debug, Clone, Copy)]
pub(super) struct Encoding {
    pub big_endian: bool,
    pub header: Scalar,
}

impl Encoding {
    /// From the `<VTKFile>` attributes (VTK's defaults: little endian, UInt32 headers).
    pub fn of(root: &Element) -> Result<Encoding, String> {
        let big_endian = match root.attribute("byte_order") {
            None | Some("LittleEndian") => false,
            Some("BigEndian") => true,
            Some(other) => {
                return Err(format!(
                    "byte_order {other:?}, expected LittleEndian or BigEndian"
                ))
            }
        };
        let header = match root.attribute("header_type") {
            None | Some("UInt32") => Scalar::U32,
            Some("UInt64") => Scalar::U64,
            Some(other) => return Err(format!("header_type {other:?}, expected UInt32 or UInt64")),
        };
        if root.attribute("compressor").is_some_and(|c| !c.is_empty()) {
            return Err("compressed data arrays are not supported".into());
        }
        Ok(Encoding { big_endian, header })
    }
}

/// A decoded data array.
#[derive(Debug)]
pub(super) struct Array {
    pub name: String,
    pub scalar: Scalar,
    pub components: usize,
    pub values: Vec<f64>,
}

/// Decode a `<DataArray>`. The values are as many as its text holds, never sized from a count
/// in the file.
pub(super) fn data_array(element: &Element, encoding: Encoding) -> Result<Array, String> {
    let name = element.attribute("Name").unwrap_or("").to_string();
    let what = || format!("DataArray {name:?}");
    let type_name = element.attribute("type").unwrap_or("");
    let scalar = Scalar::named(type_name).ok_or_else(|| {
        format!(
            "{}: type {type_name:?}, expected Int8 ... UInt64, Float32 or Float64",
            what()
        )
    })?;
    let components = match element.attribute("NumberOfComponents") {
        None => 1,
        Some(c) => c
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|&c| c >= 1)
            .ok_or_else(|| {
                format!(
                    "{}: NumberOfComponents {c:?}, expected a positive integer",
                    what()
                )
            })?,
    };
    let values = match element.attribute("format").unwrap_or("ascii") {
        "ascii" => ascii(&element.text, scalar).map_err(|e| format!("{}: {e}", what()))?,
        "binary" => {
            binary(&element.text, scalar, encoding).map_err(|e| format!("{}: {e}", what()))?
        }
        other => {
            return Err(format!(
                "{}: format {other:?}, expected ascii or binary (appended data is not supported)",
                what()
            ))
        }
    };
    Ok(Array {
        name,
        scalar,
        components,
        values,
    })
}

fn ascii(text: &str, scalar: Scalar) -> Result<Vec<f64>, String> {
    text.split_ascii_whitespace()
        .map(|word| {
            let bad = || format!("expected a {} value, found {word:?}", scalar.name());
            match scalar.range() {
                None => word.parse::<f64>().map_err(|_| bad()),
                Some((lo, hi)) => {
                    let v = word.parse::<i128>().map_err(|_| bad())?;
                    if v < lo || v > hi {
                        return Err(bad());
                    }
                    Ok(v as f64)
                }
            }
        })
        .collect()
}

fn binary(text: &str, scalar: Scalar, encoding: Encoding) -> Result<Vec<f64>, String> {
    let bytes = base64(text)?;
    let h = encoding.header.size();
    let Some((header, data)) = bytes.split_at_checked(h) else {
        return Err(format!(
            "{} bytes of binary data, shorter than its {h}-byte header",
            bytes.len()
        ));
    };
    let declared = encoding.header.decode(header, encoding.big_endian);
    if declared != data.len() as f64 {
        return Err(format!(
            "its header says {declared} bytes, the data has {}",
            data.len()
        ));
    }
    let size = scalar.size();
    if !data.len().is_multiple_of(size) {
        return Err(format!(
            "{} bytes are not a whole number of {size}-byte values",
            data.len()
        ));
    }
    Ok(data
        .chunks_exact(size)
        .map(|b| scalar.decode(b, encoding.big_endian))
        .collect())
}

/// Standard base64 (with or without `=` padding), ASCII whitespace ignored.
fn base64(text: &str) -> Result<Vec<u8>, String> {
    use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};
    use base64::Engine;
    const ENGINE: GeneralPurpose = GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        GeneralPurposeConfig::new().with_decode_padding_mode(DecodePaddingMode::Indifferent),
    );
    let compact: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    ENGINE
        .decode(&compact)
        .map_err(|e| format!("its base64 text (whitespace removed): {}", one_line(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_with_and_without_padding() {
        assert_eq!(base64("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(base64("aGVs\n bG8").unwrap(), b"hello");
        assert_eq!(base64("").unwrap(), b"");
        for bad in ["aG=Vs", "a*", "aGVsbG8=\n=", "a"] {
            let e = base64(bad).unwrap_err();
            assert!(e.starts_with("its base64 text"), "{bad:?}: {e}");
        }
    }

    #[test]
    fn xml_scans_elements_attributes_and_text() {
        let root = xml(
            "<?xml version=\"1.0\"?><!-- c --><a x='1' y=\"&lt;2&gt;\"><b/>t<!-- c -->u&amp;&#x41;\
             <![CDATA[<v>]]></a>\n",
        )
        .unwrap();
        assert_eq!(root.name, "a");
        assert_eq!(root.attribute("y"), Some("<2>"));
        assert_eq!(root.children.len(), 1);
        assert_eq!(root.text, "tu&A<v>");
        for (text, expected) in [
            ("<a><b></a>", "expected </b>, found </\"a\">"),
            ("<a>", "end of file inside <a>"),
            ("<a/><b/>", "a second root element"),
            ("<a x=1/>", "<a>: "),
            ("</a>", "without an open element"),
            ("<a>x</a>y", "text outside the root element"),
            ("<a>&foo;</a>", "unknown entity"),
            ("<a x='&foo;'/>", "attribute x: "),
            (
                "<!DOCTYPE a [<!ENTITY e 'x'>]><a>&e;</a>",
                "a DOCTYPE declaration",
            ),
            ("<a", "byte "),
            ("<a><!-- x</a>", "byte "),
            ("<>", "expected an element name"),
            ("< a/>", "expected an element name"),
            ("<a=\"1\"/>", "expected an element name"),
        ] {
            let e = xml(text).unwrap_err();
            assert!(e.contains(expected), "{text}: {e}");
            assert!(!e.contains(['\n', '\r']), "{text}: {e}");
        }
        let deep = "<a>".repeat(MAX_DEPTH + 1);
        assert!(xml(&deep).unwrap_err().contains("nested deeper"));
        let e = xml("<a\nx='1' x='2'/>").unwrap_err();
        assert!(!e.contains(['\n', '\r']), "{e}");
    }
}
