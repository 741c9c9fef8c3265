//! The JSON documents of `vorocage packing` and `vorocage analyze` (and
//! of the Python package's `analyze`), typed, each with its schema. They
//! are written as JSON values, whose keys are in alphabetical order.

use crate::analysis::packing::{FramesPooled, PackingSummary};
use crate::analyze::{AnalysedFrame, Analysis};
use crate::packing::Packing;
use crate::report::spheres::per_sphere_json;
use serde::Serialize;

/// A packing as `vorocage packing` writes it.
#[derive(Serialize)]
pub struct PackingDocument<'a> {
    schema: &'static str,
    packing: &'a Packing,
}

impl<'a> PackingDocument<'a> {
    pub fn new(packing: &'a Packing) -> Self {
        PackingDocument {
            schema: crate::packing::SCHEMA,
            packing,
        }
    }

    /// The document as JSON.
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("packings serialise")
    }
}

/// Where an analysis came from: the file, its format, the unit of length,
/// the box (and tilts) and whether the spheres were taken as soft.
#[derive(Serialize)]
pub struct Source<'a> {
    pub file: &'a str,
    pub format: &'static str,
    pub diameter: f64,
    #[serde(rename = "box")]
    pub sides: Option<[f64; 3]>,
    pub tilts: Option<[f64; 3]>,
    pub soft: bool,
}

impl<'a> Source<'a> {
    /// The source of `frame` of the file `file`.
    pub fn of(file: &'a str, frame: &AnalysedFrame, soft: bool) -> Self {
        Source {
            file,
            format: frame.format,
            diameter: frame.diameter,
            sides: frame.sides,
            tilts: frame.tilts,
            soft,
        }
    }
}

/// An analysis as `vorocage analyze --out` writes it: one frame's summary
/// and spheres, or each selected frame's and the frames pooled.
#[derive(Serialize)]
pub struct AnalysisDocument<'a> {
    schema: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    source: Option<Source<'a>>,
    #[serde(flatten)]
    frames: Frames<'a>,
}

#[derive(Serialize)]
#[serde(untagged)]
enum Frames<'a> {
    One(FrameDocument<'a>),
    Selected {
        frames: Vec<FrameDocument<'a>>,
        pooled: &'a FramesPooled,
    },
}

#[derive(Serialize)]
struct FrameDocument<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    frame: Option<usize>,
    summary: &'a PackingSummary,
    spheres: serde_json::Value,
}

impl<'a> FrameDocument<'a> {
    fn new(frame: Option<usize>, f: &'a AnalysedFrame) -> Self {
        FrameDocument {
            frame,
            summary: &f.summary,
            spheres: per_sphere_json(&f.file_positions, f.diameter, &f.spheres),
        }
    }
}

impl<'a> AnalysisDocument<'a> {
    /// One frame's analysis, without a source (the Python package's).
    pub fn frame(frame: &'a AnalysedFrame) -> Self {
        AnalysisDocument {
            schema: crate::analyze::SCHEMA,
            source: None,
            frames: Frames::One(FrameDocument::new(None, frame)),
        }
    }

    /// The analysis of the file `file` (`soft`: its spheres taken as soft).
    pub fn of_file(file: &'a str, analysis: &'a Analysis, soft: bool) -> Self {
        let source = Some(Source::of(file, &analysis.done[0], soft));
        let frames = match &analysis.pooled {
            None => Frames::One(FrameDocument::new(None, &analysis.done[0])),
            Some(pooled) => Frames::Selected {
                frames: (analysis.frames.iter().zip(&analysis.done))
                    .map(|(&k, f)| FrameDocument::new(Some(k), f))
                    .collect(),
                pooled,
            },
        };
        AnalysisDocument {
            schema: crate::analyze::SCHEMA,
            source,
            frames,
        }
    }

    /// The document as JSON.
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("analyses serialise")
    }
}
