//! `lookout gui` (and `lookout` alone): the display, on the drill, a recording or live sensors.

use anyhow::Result;
use std::path::PathBuf;

#[derive(Debug, Default, clap::Args)]
pub struct GuiArgs {
    /// Scenario file (TOML); default: the built-in drill.
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Start this many minutes into the drill (the simulation runs ahead without radar).
    #[arg(long, default_value_t = 0.0)]
    pub start_min: f64,
    /// Library of earlier voyages (voyage database); default: the demo's, built on first run.
    #[arg(long)]
    pub history: Option<PathBuf>,
    /// Replay a recorded voyage (voyage database) instead, with a transport bar.
    #[arg(long, conflicts_with_all = ["scenario", "start_min", "history"])]
    pub replay: Option<PathBuf>,
    /// With --replay: the voyage id (default: the last in the file).
    #[arg(long, requires = "replay")]
    pub voyage: Option<i64>,
    /// Record every input and command of the session into this voyage database.
    #[arg(long, conflicts_with = "replay")]
    pub record: Option<PathBuf>,
    /// Open the instructor's window too: GNSS faults injected into the drill, out of the trainee's view.
    #[arg(long, conflicts_with_all = ["replay", "live"])]
    pub instructor: bool,
    /// Live sensors instead (a config file naming the sources and outputs; see `lookout live`).
    #[arg(long, conflicts_with_all = ["replay", "scenario", "record"])]
    pub live: Option<PathBuf>,
}

pub fn run(a: GuiArgs) -> Result<()> {
    match (a.replay, a.live) {
        (Some(db), _) => lookout::ui::run_replay(&db, a.voyage),
        (None, Some(cfg)) => lookout::ui::run_live(&cfg),
        (None, None) => {
            let setup = lookout::core::drill::DrillSetup {
                scenario: a.scenario.unwrap_or_else(lookout::demo_scenario),
                start_min: a.start_min,
                history: a.history,
                record: a.record,
            };
            lookout::ui::run_drill(&setup, a.instructor)
        }
    }
}
