//! `lac-edge segment`: runs one perception backend once on an image file and prints
//! per hazard the mask area, bounding box and confidence (and text read, for signs);
//! `--out` writes the masks as a grey PNG (brighter = higher anxiety).

use std::path::PathBuf;

use anyhow::{Context, bail};
use clap::Args;
use lac_edge::map::Anxiety;
use lac_edge::perceive::onnx::{GroundedConfig, GroundedSegmenter, RuntimeConfig};
use lac_edge::perceive::raster::still_frame;
use lac_edge::perceive::text_signs::{SignReader, SignReaderConfig};
use lac_edge::perceive::{HazardQuery, Segmentation, Segmenter};
use lac_shared::RgbdFrame;
use serde_json::json;

#[derive(Debug, Args)]
pub struct SegmentArgs {
    /// Backend: `onnx-grounded` or `text-signs`.
    #[arg(long)]
    backend: String,
    /// Colour image (PNG, JPEG or PNM).
    #[arg(long)]
    image: PathBuf,
    /// Comma-separated hazard labels, e.g. "closed door,chair with a seated person".
    #[arg(long, default_value = "")]
    labels: String,
    /// Anxiety given to every label (1..3).
    #[arg(long, default_value_t = 2)]
    anxiety: u8,
    /// Model directory (default: models/grounded or models/ppocr).
    #[arg(long)]
    models: Option<PathBuf>,
    /// Threads per operator (0 = ONNX Runtime's choice).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write the masks here as a PNG.
    #[arg(long)]
    out: Option<PathBuf>,
}

fn frame_from(path: &PathBuf) -> anyhow::Result<RgbdFrame> {
    let img =
        image::open(path).with_context(|| format!("reading image {}", path.display()))?.to_rgb8();
    Ok(still_frame(img, "cli"))
}

fn backend(args: &SegmentArgs) -> anyhow::Result<Box<dyn Segmenter>> {
    let runtime = RuntimeConfig { intra_op_threads: args.threads, ..RuntimeConfig::default() };
    match args.backend.as_str() {
        "onnx-grounded" => {
            let config = GroundedConfig {
                models: args.models.clone().unwrap_or_else(|| GroundedConfig::default().models),
                runtime,
                ..GroundedConfig::default()
            };
            Ok(Box::new(GroundedSegmenter::new(config)?))
        }
        "text-signs" => {
            let config = SignReaderConfig {
                models: args.models.clone().unwrap_or_else(|| SignReaderConfig::default().models),
                runtime,
                ..SignReaderConfig::default()
            };
            Ok(Box::new(SignReader::new(config)?))
        }
        other => bail!("unknown backend `{other}` (expected onnx-grounded or text-signs)"),
    }
}

fn write_png(path: &PathBuf, seg: &Segmentation) -> anyhow::Result<()> {
    let mut grey = vec![0u8; seg.width * seg.height];
    for m in &seg.masks {
        let v = match m.anxiety {
            Anxiety::Unscored => 64,
            Anxiety::Level(l) => 85u8.saturating_mul(l.clamp(1, 3)),
        };
        grey.iter_mut().zip(&m.mask).filter(|(_, m)| **m != 0).for_each(|(g, _)| *g = (*g).max(v));
    }
    let img = image::GrayImage::from_raw(seg.width as u32, seg.height as u32, grey)
        .context("mask size")?;
    img.save(path).with_context(|| format!("writing {}", path.display()))
}

pub fn run(args: SegmentArgs) -> anyhow::Result<()> {
    let anxiety = Anxiety::Level(args.anxiety);
    if !(1..=3).contains(&args.anxiety) {
        bail!("--anxiety {} not in 1..=3", args.anxiety);
    }
    let hazards: Vec<HazardQuery> = args
        .labels
        .split(',')
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .map(|label| HazardQuery { label: label.to_string(), anxiety })
        .collect();
    let frame = frame_from(&args.image)?;
    let mut segmenter = backend(&args)?;
    let seg = segmenter.segment(&frame, &hazards)?;
    let hazards_json: Vec<_> = seg
        .masks
        .iter()
        .map(|m| {
            json!({
                "label": m.label,
                "anxiety": m.anxiety.level(),
                "confidence": m.confidence,
                "area": m.area(),
                "bbox": m.bounding_box(seg.width).map(|(a, b, c, d)| [a, b, c, d]),
                "text": m.text,
            })
        })
        .collect();
    if args.json {
        let out = json!({
            "backend": segmenter.name(),
            "image": args.image,
            "width": seg.width,
            "height": seg.height,
            "hazards": hazards_json,
            "timings_ms": seg.timings_ms,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        for m in &seg.masks {
            let bbox = m.bounding_box(seg.width);
            let text = m.text.as_deref().map(|t| format!(" text \"{t}\"")).unwrap_or_default();
            println!(
                "{}: anxiety {} confidence {:.3} area {} bbox {:?}{text}",
                m.label,
                m.anxiety.level(),
                m.confidence,
                m.area(),
                bbox
            );
        }
        if seg.masks.is_empty() {
            println!("no hazard found");
        }
    }
    if let Some(path) = &args.out {
        write_png(path, &seg)?;
    }
    Ok(())
}
