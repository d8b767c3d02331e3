//! Reading a batch: a JSON body (`{"dataset"?, "method"?, "include_forearm"?, "extrapolate"?,
//! "sharing"?, "without"?, "points": [...]}`) or CSV text (a header naming the columns, one point a row) into
//! [`BatchPoint`]s. What is wrong with the whole body (not JSON, an unknown top-level field, a
//! CSV header without a muscle column, more than [`MAX_POINTS`] points) refuses the batch;
//! what is wrong with one point (a field of the wrong type, an unknown field, a cell that is not
//! a number) becomes that point's problem and the rest are read on.
//!
//! Speed: a batch of 100 000 points must be read in a few milliseconds, so points are read by a
//! hand-written serde visitor straight into [`BatchPoint`] (no `serde_json::Value` per point),
//! and text borrows from the body unless it needs unescaping.
//!
//! Depends on: `app::effort` (the method's, sharing's and without's name rules), `app::error` and the batch's types
//! (`super::point`).

use std::borrow::Cow;
use std::fmt;

use serde::de::{self, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

use super::point::{BatchPoint, SettingsGiven, MAX_POINTS, POINT_FIELDS};
use crate::app::effort::{parse_method, parse_sharing, parse_without};
use crate::app::error::AppError;

/// A JSON batch: the settings its body gives, and its points.
#[derive(Debug)]
pub struct JsonBatch<'a> {
    pub settings: SettingsGiven,
    pub points: Vec<BatchPoint<'a>>,
}

/// The whole body; its own fields are checked strictly (absent is the default, `null` is not a
/// value of theirs), the points leniently (see [`Points`]).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Body<'a> {
    #[serde(default, deserialize_with = "present")]
    dataset: Option<String>,
    #[serde(default, deserialize_with = "present")]
    method: Option<String>,
    #[serde(default, deserialize_with = "present")]
    include_forearm: Option<bool>,
    #[serde(default, deserialize_with = "present")]
    extrapolate: Option<bool>,
    #[serde(default, deserialize_with = "present")]
    sharing: Option<String>,
    /// Comma-separated muscle ids, as in the query string.
    #[serde(default, deserialize_with = "present")]
    without: Option<String>,
    #[serde(borrow)]
    points: Points<'a>,
}

/// A field that is there has a value of its type (`Option`'s own reading would take `null`).
fn present<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<Option<T>, D::Error> {
    T::deserialize(d).map(Some)
}

/// Reads a JSON batch; a 400-kind error names the top-level field that is wrong.
pub fn read_json(body: &[u8]) -> Result<JsonBatch<'_>, AppError> {
    let mut de = serde_json::Deserializer::from_slice(body);
    let parsed = match Body::deserialize(&mut de).and_then(|parsed| de.end().map(|()| parsed)) {
        Ok(parsed) => parsed,
        Err(_) => return Err(body_problem(body)),
    };
    check_count(parsed.points.total)?;
    let method = parsed.method.as_deref().map(parse_method).transpose()?;
    let sharing = parsed.sharing.as_deref().map(parse_sharing).transpose()?;
    let without = parsed.without.as_deref().map(parse_without).transpose()?;
    if parsed.dataset.as_deref() == Some("") {
        return Err(AppError::malformed("dataset", "'dataset' is empty"));
    }
    Ok(JsonBatch {
        settings: SettingsGiven {
            dataset: parsed.dataset,
            method,
            include_forearm: parsed.include_forearm,
            extrapolate: parsed.extrapolate,
            sharing,
            without,
        },
        points: parsed.points.points,
    })
}

/// What is wrong with a body that does not read, naming the field (serde's path). A second
/// pass: tracking the path costs an allocation per key, which a body that reads does not pay.
fn body_problem(body: &[u8]) -> AppError {
    let mut de = serde_json::Deserializer::from_slice(body);
    let inner = match serde_path_to_error::deserialize::<_, Body>(&mut de) {
        Err(e) => {
            let path = e.path().to_string();
            let field = if path == "." {
                "body".to_string()
            } else {
                path
            };
            return AppError::malformed(&field, format!("invalid request body: {}", e.inner()));
        }
        Ok(_) => match de.end() {
            Err(e) => e.to_string(),
            Ok(()) => "it does not read".to_string(),
        },
    };
    AppError::malformed("body", format!("invalid request body: {inner}"))
}

/// More than [`MAX_POINTS`] refuses the whole batch, saying the limit.
fn check_count(total: usize) -> Result<(), AppError> {
    if total > MAX_POINTS {
        return Err(AppError::TooLarge(format!(
            "a batch holds at most {MAX_POINTS} points, got {total}; split it into several requests"
        )));
    }
    Ok(())
}

/// The `points` array: at most [`MAX_POINTS`] kept, the rest only counted (so the refusal can
/// say how many there were without holding them).
struct Points<'a> {
    points: Vec<BatchPoint<'a>>,
    total: usize,
}

impl<'de: 'a, 'a> Deserialize<'de> for Points<'a> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct PointsVisitor<'a>(std::marker::PhantomData<&'a ()>);
        impl<'de: 'a, 'a> Visitor<'de> for PointsVisitor<'a> {
            type Value = Points<'a>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an array of points")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Points<'a>, A::Error> {
                let mut points = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(MAX_POINTS));
                let mut total = 0;
                while total < MAX_POINTS {
                    match seq.next_element::<BatchPoint<'a>>()? {
                        Some(point) => points.push(point),
                        None => return Ok(Points { points, total }),
                    }
                    total += 1;
                }
                while seq.next_element::<IgnoredAny>()?.is_some() {
                    total += 1;
                }
                Ok(Points { points, total })
            }
        }
        deserializer.deserialize_seq(PointsVisitor(std::marker::PhantomData))
    }
}

/// Any JSON value, kept only as far as a point's field needs it.
enum Lenient<'a> {
    Number(f64),
    Text(Cow<'a, str>),
    Null,
    /// Anything else, by the name a message gives it.
    Other(&'static str),
}

impl Lenient<'_> {
    fn kind(&self) -> &'static str {
        match self {
            Self::Number(_) => "a number",
            Self::Text(_) => "a string",
            Self::Null => "null",
            Self::Other(kind) => kind,
        }
    }
}

impl<'de: 'a, 'a> Deserialize<'de> for Lenient<'a> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(LenientVisitor(std::marker::PhantomData))
    }
}

struct LenientVisitor<'a>(std::marker::PhantomData<&'a ()>);

impl<'de: 'a, 'a> Visitor<'de> for LenientVisitor<'a> {
    type Value = Lenient<'a>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E: de::Error>(self, _: bool) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Other("a boolean"))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Number(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Number(v as f64))
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Number(v))
    }
    fn visit_borrowed_str<E: de::Error>(self, v: &'de str) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Text(Cow::Borrowed(v)))
    }
    fn visit_str<E: de::Error>(self, v: &str) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Text(Cow::Owned(v.to_string())))
    }
    fn visit_string<E: de::Error>(self, v: String) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Text(Cow::Owned(v)))
    }
    fn visit_unit<E: de::Error>(self) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Null)
    }
    fn visit_none<E: de::Error>(self) -> Result<Lenient<'a>, E> {
        Ok(Lenient::Null)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Lenient<'a>, A::Error> {
        while seq.next_element::<IgnoredAny>()?.is_some() {}
        Ok(Lenient::Other("an array"))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Lenient<'a>, A::Error> {
        while map.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
        Ok(Lenient::Other("an object"))
    }
}

impl<'de: 'a, 'a> Deserialize<'de> for BatchPoint<'a> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(PointVisitor(std::marker::PhantomData))
    }
}

/// Reads an object into a point, field by field; anything that is not an object is a point
/// whose problem says so.
struct PointVisitor<'a>(std::marker::PhantomData<&'a ()>);

impl<'a> PointVisitor<'a> {
    fn not_an_object(kind: &str) -> BatchPoint<'a> {
        let mut point = BatchPoint::default();
        point.note_problem(AppError::malformed(
            "point",
            format!("a point is a JSON object, got {kind}"),
        ));
        point
    }
}

impl<'de: 'a, 'a> Visitor<'de> for PointVisitor<'a> {
    type Value = BatchPoint<'a>;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a point object")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<BatchPoint<'a>, A::Error> {
        let mut point = BatchPoint::default();
        while let Some(key) = map.next_key::<Lenient<'a>>()? {
            let value = map.next_value::<Lenient<'a>>()?;
            let Lenient::Text(name) = key else {
                continue; // JSON object keys are always strings
            };
            set_field(&mut point, &name, value);
        }
        Ok(point)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<BatchPoint<'a>, A::Error> {
        while seq.next_element::<IgnoredAny>()?.is_some() {}
        Ok(Self::not_an_object("an array"))
    }
    fn visit_bool<E: de::Error>(self, _: bool) -> Result<BatchPoint<'a>, E> {
        Ok(Self::not_an_object("a boolean"))
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<BatchPoint<'a>, E> {
        Ok(Self::not_an_object("a number"))
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<BatchPoint<'a>, E> {
        Ok(Self::not_an_object("a number"))
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<BatchPoint<'a>, E> {
        Ok(Self::not_an_object("a number"))
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<BatchPoint<'a>, E> {
        Ok(Self::not_an_object("a string"))
    }
    fn visit_unit<E: de::Error>(self) -> Result<BatchPoint<'a>, E> {
        Ok(Self::not_an_object("null"))
    }
    fn visit_none<E: de::Error>(self) -> Result<BatchPoint<'a>, E> {
        Ok(Self::not_an_object("null"))
    }
}

/// One field of a JSON point. `null` is the same as leaving the field out (what data-frame
/// exports write for a missing value).
fn set_field<'a>(point: &mut BatchPoint<'a>, name: &str, value: Lenient<'a>) {
    let outcome = match name {
        "muscle" => text(name, value).and_then(|v| fill(name, &mut point.muscle, v)),
        "id" => id(value).and_then(|v| fill(name, &mut point.id, v)),
        "angle" => number(name, &value).and_then(|v| fill(name, &mut point.angle_deg, v)),
        "flexion_deg" => number(name, &value).and_then(|v| fill(name, &mut point.flexion_deg, v)),
        "load" => number(name, &value).and_then(|v| fill(name, &mut point.load_n, v)),
        "mass_kg" => number(name, &value).and_then(|v| fill(name, &mut point.mass_kg, v)),
        unknown => Err(unknown_field(unknown, "field")),
    };
    if let Err(problem) = outcome {
        point.note_problem(problem);
    }
}

/// Sets a field once; a second value for it is the point's problem.
fn fill<T>(name: &str, slot: &mut Option<T>, value: Option<T>) -> Result<(), AppError> {
    if value.is_some() && slot.is_some() {
        return Err(AppError::malformed(
            name,
            format!("'{name}' is given more than once in a point"),
        ));
    }
    if value.is_some() {
        *slot = value;
    }
    Ok(())
}

fn unknown_field(name: &str, what: &str) -> AppError {
    AppError::Malformed {
        parameter: name.to_string(),
        detail: format!("unknown {what} '{name}'"),
        valid: Some(POINT_FIELDS.iter().map(|s| s.to_string()).collect()),
    }
}

fn number(name: &str, value: &Lenient) -> Result<Option<f64>, AppError> {
    match value {
        Lenient::Number(v) => Ok(Some(*v)),
        Lenient::Null => Ok(None),
        other => Err(AppError::malformed(
            name,
            format!("'{name}' must be a number, got {}", other.kind()),
        )),
    }
}

fn text<'a>(name: &str, value: Lenient<'a>) -> Result<Option<Cow<'a, str>>, AppError> {
    match value {
        Lenient::Text(v) => Ok(Some(v)),
        Lenient::Null => Ok(None),
        other => Err(AppError::malformed(
            name,
            format!("'{name}' must be a string, got {}", other.kind()),
        )),
    }
}

/// An id is a string or a number (a frame number); the answer echoes it as text.
fn id(value: Lenient<'_>) -> Result<Option<Cow<'_, str>>, AppError> {
    match value {
        Lenient::Number(v) => Ok(Some(Cow::Owned(v.to_string()))),
        other => text("id", other),
    }
}

/// Reads CSV text: a header row naming the columns (any order; `muscle`, `angle` or
/// `flexion_deg`, `load` or `mass_kg`, optionally `id` and the other of each pair), then one
/// point a row. RFC 4180 quoting; CRLF or LF line ends; a UTF-8 byte-order mark and blank lines
/// are skipped; an empty cell is a value left out.
pub fn read_csv(text: &str) -> Result<Vec<BatchPoint<'_>>, AppError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut records = CsvRecords { text, at: 0 };
    let mut cells = Vec::new();
    let columns = loop {
        if !records.next_record(&mut cells) {
            return Err(AppError::malformed(
                "body",
                "the CSV body is empty: it needs a header row such as muscle,angle,load",
            ));
        }
        if !is_blank(&cells) {
            break header_columns(&cells)?;
        }
    };
    let mut points = Vec::new();
    let mut total = 0;
    while records.next_record(&mut cells) {
        if is_blank(&cells) {
            continue;
        }
        total += 1;
        if total <= MAX_POINTS {
            points.push(csv_point(&columns, &mut cells));
        }
    }
    check_count(total)?;
    Ok(points)
}

/// A point's field, by column.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Column {
    Muscle,
    Angle,
    Flexion,
    Load,
    Mass,
    Id,
}

fn header_columns(cells: &[Cow<'_, str>]) -> Result<Vec<Column>, AppError> {
    let mut columns = Vec::with_capacity(cells.len());
    for cell in cells {
        let name = cell.trim();
        let column = match name {
            "muscle" => Column::Muscle,
            "angle" => Column::Angle,
            "flexion_deg" => Column::Flexion,
            "load" => Column::Load,
            "mass_kg" => Column::Mass,
            "id" => Column::Id,
            unknown => return Err(unknown_field(unknown, "CSV column")),
        };
        if columns.contains(&column) {
            return Err(AppError::malformed(
                name,
                format!("the CSV header names the column '{name}' twice"),
            ));
        }
        columns.push(column);
    }
    let has = |c: Column| columns.contains(&c);
    if !(has(Column::Muscle)
        && (has(Column::Angle) || has(Column::Flexion))
        && (has(Column::Load) || has(Column::Mass)))
    {
        return Err(AppError::Malformed {
            parameter: "header".into(),
            detail: "the CSV header needs a muscle column, an angle or flexion_deg column and a \
                     load or mass_kg column, e.g. muscle,angle,load"
                .into(),
            valid: Some(POINT_FIELDS.iter().map(|s| s.to_string()).collect()),
        });
    }
    Ok(columns)
}

fn csv_point<'a>(columns: &[Column], cells: &mut Vec<Cow<'a, str>>) -> BatchPoint<'a> {
    let mut point = BatchPoint::default();
    if cells.len() != columns.len() {
        point.note_problem(AppError::malformed(
            "row",
            format!(
                "the row has {} cells, the header {} columns",
                cells.len(),
                columns.len()
            ),
        ));
    }
    for (column, cell) in columns.iter().zip(cells.drain(..)) {
        let value = match cell {
            Cow::Borrowed(v) => Cow::Borrowed(v.trim()),
            Cow::Owned(v) => Cow::Owned(v.trim().to_string()),
        };
        if value.is_empty() {
            continue;
        }
        let outcome = match column {
            Column::Muscle => {
                point.muscle = Some(value);
                continue;
            }
            Column::Id => {
                point.id = Some(value);
                continue;
            }
            Column::Angle => cell_number("angle", &value).map(|v| point.angle_deg = Some(v)),
            Column::Flexion => {
                cell_number("flexion_deg", &value).map(|v| point.flexion_deg = Some(v))
            }
            Column::Load => cell_number("load", &value).map(|v| point.load_n = Some(v)),
            Column::Mass => cell_number("mass_kg", &value).map(|v| point.mass_kg = Some(v)),
        };
        if let Err(problem) = outcome {
            point.note_problem(problem);
        }
    }
    cells.clear();
    point
}

fn cell_number(name: &str, cell: &str) -> Result<f64, AppError> {
    cell.parse().map_err(|_| {
        AppError::malformed(
            name,
            format!("column '{name}' must be a number, got '{cell}'"),
        )
    })
}

fn is_blank(cells: &[Cow<'_, str>]) -> bool {
    cells.iter().all(|c| c.trim().is_empty())
}

/// RFC 4180 records over borrowed text: a cell borrows unless it is quoted with doubled quotes
/// inside.
struct CsvRecords<'a> {
    text: &'a str,
    at: usize,
}

impl<'a> CsvRecords<'a> {
    /// Reads the next record's cells into `cells` (cleared first); false at the end.
    fn next_record(&mut self, cells: &mut Vec<Cow<'a, str>>) -> bool {
        cells.clear();
        let bytes = self.text.as_bytes();
        if self.at >= bytes.len() {
            return false;
        }
        loop {
            let (cell, end) = self.cell();
            cells.push(cell);
            match bytes.get(end) {
                Some(b',') => self.at = end + 1,
                Some(b'\r') if bytes.get(end + 1) == Some(&b'\n') => {
                    self.at = end + 2;
                    return true;
                }
                Some(b'\n') | Some(b'\r') => {
                    self.at = end + 1;
                    return true;
                }
                _ => {
                    self.at = bytes.len();
                    return true;
                }
            }
        }
    }

    /// The cell starting at `self.at` and the index just past it.
    fn cell(&self) -> (Cow<'a, str>, usize) {
        let bytes = self.text.as_bytes();
        let start = self.at;
        if bytes.get(start) != Some(&b'"') {
            let end = bytes[start..]
                .iter()
                .position(|b| matches!(b, b',' | b'\n' | b'\r'))
                .map_or(bytes.len(), |n| start + n);
            return (Cow::Borrowed(&self.text[start..end]), end);
        }
        // Quoted: up to the quote that is not doubled; text after it up to the separator is
        // kept as written (lenient, like most spreadsheet readers).
        let mut owned: Option<String> = None;
        let mut from = start + 1;
        let mut i = from;
        while i < bytes.len() {
            if bytes[i] == b'"' {
                if bytes.get(i + 1) == Some(&b'"') {
                    owned
                        .get_or_insert_with(String::new)
                        .push_str(&self.text[from..=i]);
                    i += 2;
                    from = i;
                    continue;
                }
                let inner = match owned {
                    Some(mut s) => {
                        s.push_str(&self.text[from..i]);
                        Cow::Owned(s)
                    }
                    None => Cow::Borrowed(&self.text[from..i]),
                };
                let end = bytes[i + 1..]
                    .iter()
                    .position(|b| matches!(b, b',' | b'\n' | b'\r'))
                    .map_or(bytes.len(), |n| i + 1 + n);
                let rest = &self.text[i + 1..end];
                if rest.is_empty() {
                    return (inner, end);
                }
                return (Cow::Owned(format!("{inner}{rest}")), end);
            }
            i += 1;
        }
        // An unterminated quote runs to the end of the text.
        let mut s = owned.unwrap_or_default();
        s.push_str(&self.text[from..]);
        (Cow::Owned(s), bytes.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn records(text: &str) -> Vec<Vec<String>> {
        let mut r = CsvRecords { text, at: 0 };
        let mut cells = Vec::new();
        let mut out = Vec::new();
        while r.next_record(&mut cells) {
            out.push(cells.iter().map(|c| c.to_string()).collect());
        }
        out
    }

    #[test]
    fn csv_records_follow_rfc_4180() {
        assert_eq!(
            records("a,b\r\n\"x,1\",\"say \"\"hi\"\"\"\n,\n"),
            vec![
                vec!["a".to_string(), "b".into()],
                vec!["x,1".into(), "say \"hi\"".into()],
                vec!["".into(), "".into()],
            ]
        );
        assert_eq!(
            records("a\n\"multi\nline\""),
            vec![vec!["a".to_string()], vec!["multi\nline".into()]]
        );
    }

    #[test]
    fn a_bad_cell_is_its_points_problem_and_the_others_read_on() {
        let points = read_csv("muscle,angle,load\nlong_biceps,abc,10\nBRA,90,5\n").unwrap();
        assert_eq!(points.len(), 2);
        assert!(points[0]
            .problem
            .as_ref()
            .unwrap()
            .to_string()
            .contains("'angle'"));
        assert!(points[1].problem.is_none());
        assert_eq!(points[1].angle_deg, Some(90.0));
    }

    #[test]
    fn a_json_point_of_the_wrong_shape_is_its_own_problem() {
        let body = br#"{"points": [{"muscle": "BRA", "angle": "90", "load": 5}, 7,
            {"muscle": "BRA", "angle": 90, "load": 5, "id": 3, "colour": "red"},
            {"muscle": "BRA", "angle": 90, "load": 5, "id": "a\"b"}]}"#;
        let batch = read_json(body).unwrap();
        assert_eq!(batch.points.len(), 4);
        let problem = |i: usize| batch.points[i].problem.as_ref().map(|p| p.to_string());
        assert_eq!(
            problem(0).unwrap(),
            "'angle' must be a number, got a string"
        );
        assert_eq!(
            problem(1).unwrap(),
            "a point is a JSON object, got a number"
        );
        assert_eq!(problem(2).unwrap(), "unknown field 'colour'");
        assert_eq!(batch.points[2].id.as_deref(), Some("3"));
        assert_eq!(problem(3), None);
        assert_eq!(batch.points[3].id.as_deref(), Some("a\"b"));
    }
}
