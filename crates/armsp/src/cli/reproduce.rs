//! `armsp reproduce`.

use std::path::PathBuf;

use anyhow::bail;

use crate::outputs::{OutDir, Pictures};
use crate::reproduce::{self, Chapter, Options};

/// Arguments of `armsp reproduce`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReproduceArgs {
    /// A reduced run of each chapter, for CI and a first look.
    #[arg(long)]
    quick: bool,
    /// One chapter only: ch3, ch4 or ch5.
    #[arg(long, value_name = "CHAPTER")]
    only: Option<String>,
    /// Output directory: REPORT.md, the figures under the thesis's numbers, the raw rows.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Pictures in --out: png or svg.
    #[arg(long, value_enum, default_value_t, value_name = "FORMAT")]
    pictures: Pictures,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
}

pub fn run(a: ReproduceArgs) -> anyhow::Result<()> {
    let Some(ext) = a.pictures.extension() else {
        bail!("--pictures none: the reproduction is its figures (allowed: png, svg)");
    };
    let only = a.only.as_deref().map(Chapter::parse).transpose()?;
    let options = Options {
        quick: a.quick,
        only,
        seed: a.seed,
    };
    // Fail before the work if the output cannot be written.
    drop(OutDir::prepare(&a.out)?);
    let pool = super::run::pool(a.threads)?;
    let rep = pool.install(|| reproduce::run(&options))?;
    let dir = OutDir::with_pictures(&a.out, a.pictures)?;
    for (stem, fig) in rep.figures {
        dir.figure(&stem, || fig)?;
    }
    for (name, text) in &rep.data {
        dir.write(name, text.as_bytes())?;
    }
    let report = if ext == "png" {
        rep.report
    } else {
        rep.report.replace(".png)", &format!(".{ext})"))
    };
    dir.write("REPORT.md", report.as_bytes())?;
    let d = dir.commit()?;
    outln!("{report}");
    outln!("outputs → {}", d.display());
    Ok(())
}
