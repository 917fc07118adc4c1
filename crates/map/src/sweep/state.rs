//! sweep.json, the state of an output folder: the normalised spec and its digests, the shard,
//! the common grid and the backend. A rerun compares itself against it before resuming.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::SweepError;
use super::spec::SweepSpec;
use crate::input::{read_capped, STATE_CAP};
use deltaspace_model::{excerpt, BoxMm, EXCERPT_CHARS};

/// File format version of sweep.json (and of the results.csv beside it): 2 added the
/// `row_digest` column.
pub const FORMAT: u32 = 2;

/// Part K of N (1-based): design i belongs to part (i mod N) + 1, so every part gets an even
/// share of every region of the parameter space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// `K/N` with 1 <= K <= N.
    pub fn parse(text: &str) -> Result<Self, SweepError> {
        let bad = |message: &str| SweepError::BadShard {
            text: text.to_string(),
            message: message.to_string(),
        };
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("no '/' between K and N"))?;
        let index: u64 = k
            .trim()
            .parse()
            .map_err(|_| bad("K is not a whole number"))?;
        let count: u64 = n
            .trim()
            .parse()
            .map_err(|_| bad("N is not a whole number"))?;
        if count == 0 {
            return Err(bad("N must be >= 1"));
        }
        if index == 0 || index > count {
            return Err(bad("K must be in 1..=N (a 0-based array index needs +1)"));
        }
        Ok(Shard { index, count })
    }

    pub fn contains(&self, design: u64) -> bool {
        design % self.count == self.index - 1
    }

    /// The designs of this part, in increasing order.
    pub fn designs(&self, total: u64) -> impl Iterator<Item = u64> {
        (self.index - 1..total).step_by(self.count as usize)
    }

    pub fn size(&self, total: u64) -> u64 {
        total.saturating_sub(self.index - 1).div_ceil(self.count)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct State {
    pub format: u32,
    /// Digest of what determines the rows (robot, params, grid, diameter, thresholds).
    pub table_hash: String,
    /// Digest of the whole normalised spec.
    pub spec_hash: String,
    /// Designs in the whole sweep (all shards).
    pub designs: u64,
    pub shard: Shard,
    /// The common grid: `None` when no design is valid.
    pub box_mm: Option<BoxMm>,
    pub dims: Option<[u32; 3]>,
    pub samples_per_design: u64,
    /// "gpu" or "cpu": rows of the two are never mixed in one table.
    pub backend: String,
    pub adapter: String,
    pub spec: SweepSpec,
    /// `spec` and `box_mm` again, as TOML: serde_json's default float parser can be one ulp
    /// off on 17-digit numbers, the toml crate's is exact, and a resumed or merged run must
    /// see the very numbers of the first.
    #[serde(default)]
    pub exact: String,
}

/// What [`State::exact`] holds.
#[derive(Serialize, Deserialize)]
struct Exact {
    box_mm: Option<BoxMm>,
    spec: SweepSpec,
}

impl State {
    pub const FILE: &'static str = "sweep.json";

    /// The state in `dir`, if it has one (read up to [`STATE_CAP`] bytes). Its digests must
    /// be those of the spec it holds: a hand-edited spec in sweep.json is refused.
    pub fn read(dir: &Path) -> Result<Option<State>, SweepError> {
        let path = dir.join(Self::FILE);
        if !path.exists() {
            return Ok(None);
        }
        let text =
            read_capped(&path, STATE_CAP, "sweep state file").map_err(|err| SweepError::Read {
                path: path.display().to_string(),
                message: err.to_string(),
            })?;
        let parse = |message: String| SweepError::Parse {
            origin: path.display().to_string(),
            message: format!(
                "not a sweep state file: {}",
                excerpt(&message, 4 * EXCERPT_CHARS)
            ),
        };
        #[derive(Deserialize)]
        struct Format {
            format: u32,
        }
        let format: Format = serde_json::from_str(&text).map_err(|err| parse(err.to_string()))?;
        if format.format != FORMAT {
            return Err(SweepError::Parse {
                origin: path.display().to_string(),
                message: format!(
                    "format {} (this build reads {FORMAT}: results.csv rows carry a \
                     row_digest); rerun the sweep with --restart to compute it anew",
                    format.format
                ),
            });
        }
        let mut state: State = serde_json::from_str(&text).map_err(|err| parse(err.to_string()))?;
        let exact: Exact = toml::from_str(&state.exact).map_err(|err| parse(err.to_string()))?;
        state.spec = exact.spec;
        state.box_mm = exact.box_mm;
        state.spec.check()?;
        if state.table_hash != state.spec.table_hash() || state.spec_hash != state.spec.spec_hash()
        {
            return Err(parse(
                "its table_hash or spec_hash is not the digest of the spec it holds (was it \
                 edited?)"
                    .into(),
            ));
        }
        Ok(Some(state))
    }

    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let path = dir.join(Self::FILE);
        let exact = Exact {
            box_mm: self.box_mm,
            spec: self.spec.clone(),
        };
        let state = State {
            exact: toml::to_string(&exact).expect("a sweep spec serialises to TOML"),
            ..self.clone()
        };
        let json = serde_json::to_string_pretty(&state).expect("plain JSON");
        crate::write_atomic(&path, |w| writeln!(w, "{json}"))
            .map_err(|err| SweepError::from_output(&path, err))
    }
}
