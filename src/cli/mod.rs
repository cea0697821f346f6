//! The `lookout` command line: the clap types, one file per verb, and what they share.

mod chart;
mod debrief;
mod gui;
mod import;
mod inspect;
mod library;
mod live;
mod match_images;
mod monitor;
mod radars;
mod relpos;
mod replay;
mod report;
mod route;
mod sim;
mod track;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "lookout", version, about = "Radar and chart display for navigators (not certified for navigation)")]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Verb>,
}

#[derive(Subcommand)]
enum Verb {
    /// Open the chart and radar display (the default: the built-in Incheon–Deokjeokdo drill).
    Gui(gui::GuiArgs),
    /// Simulate a scenario headless and record it, with ground truth, into a voyage database.
    Sim(sim::SimArgs),
    /// Route monitoring (seed 000 Ph1 A–D) of fixes X.csv (time_utc,lat,lon,cog_deg,sog_kn); one A.csv row per fix.
    Monitor(monitor::MonitorArgs),
    /// Radar fix (seed 000 Ph2-C): where the current radar image lies in the reference image.
    Match(match_images::MatchArgs),
    /// Build a library of earlier voyages by sailing a scenario's route again with realistic spread.
    Library(library::LibraryArgs),
    /// The voyage report (Step D): every situation and alert of a recorded voyage, Markdown and CSV.
    Report(report::ReportArgs),
    /// Import a real recording (a network capture or an NMEA 0183 log) into a voyage database.
    Import(import::ImportArgs),
    /// Run the engine on live sensors (NMEA over UDP/TCP/serial, IEC 61162-450, Navico/Garmin/Raymarine spokes) and send TTM/TLL/OSD/ALF.
    Live(live::LiveArgs),
    /// Radars on the network (Navico, Garmin, Raymarine), found from their beacons, with the config that shows each.
    Radars(radars::RadarsArgs),
    /// Run the whole engine over a recorded voyage and write the Step-D report.
    Replay(replay::ReplayArgs),
    /// The developer's inspector headless: why the tracker and the plot extractor did what they did at a moment of a recording, as JSON.
    Inspect(inspect::InspectArgs),
    /// The trainer's drill debrief: time to alarm, time to a confirmed radar fix, each fix's error, the tracks plotted.
    Debrief(debrief::DebriefArgs),
    /// Track plots (ATA): P.csv scan,time_s,range_m,bearing_deg[,amplitude]; O.csv time_s,x_m,y_m,hdg_deg.
    Track(track::TrackArgs),
    /// The relative-position format of seed 001: MSE table, codes for given targets, plot.
    Relpos(relpos::RelposArgs),
    /// S-57 ENC cells with their updates: `chart summary`, `chart info` (CSV class,count), `chart depth`.
    Chart(chart::ChartArgs),
    /// Routes: `route check` against an ENC for the ship's draught (IEC 61174).
    Route(route::RouteArgs),
}

impl Cli {
    /// Runs the verb (the GUI on the built-in drill without one).
    pub fn run(self) -> anyhow::Result<()> {
        match self.command.unwrap_or(Verb::Gui(gui::GuiArgs::default())) {
            Verb::Gui(a) => gui::run(a),
            Verb::Sim(a) => sim::run(a),
            Verb::Monitor(a) => monitor::run(a),
            Verb::Match(a) => match_images::run(a),
            Verb::Library(a) => library::run(a),
            Verb::Report(a) => report::run(a),
            Verb::Import(a) => import::run(a),
            Verb::Live(a) => live::run(a),
            Verb::Radars(a) => radars::run(a),
            Verb::Replay(a) => replay::run(a),
            Verb::Inspect(a) => inspect::run(a),
            Verb::Debrief(a) => debrief::run(a),
            Verb::Track(a) => track::run(a),
            Verb::Relpos(a) => relpos::run(a),
            Verb::Chart(a) => chart::run(a),
            Verb::Route(a) => route::run(a),
        }
    }
}

/// What `--history` names, once or twice: a voyage database (the ship's own library, asked
/// first) and a fleet's library on a server (a `postgresql://` URL).
#[derive(Debug, Default)]
pub struct HistoryChoice {
    pub file: Option<std::path::PathBuf>,
    pub server: Option<lookout::fleet::Server>,
}

impl HistoryChoice {
    pub fn parse(values: &[String]) -> anyhow::Result<HistoryChoice> {
        let mut c = HistoryChoice::default();
        for v in values {
            if lookout::fleet::is_server_url(v) {
                anyhow::ensure!(c.server.is_none(), "--history {v}: a fleet library is named twice; give one URL");
                c.server = Some(lookout::fleet::Server::parse(v)?);
            } else {
                anyhow::ensure!(
                    c.file.is_none(),
                    "--history {v}: a voyage database is named twice; give one file (and a URL, if you like)"
                );
                c.file = Some(v.into());
            }
        }
        Ok(c)
    }

    /// The server's two sources, connected now (a wrong URL or password is said at once).
    pub fn fleet(&self) -> anyhow::Result<Option<lookout::core::drill::LibrarySources>> {
        Ok(match &self.server {
            Some(s) => Some(lookout::fleet::open_sources(s)?),
            None => None,
        })
    }
}

/// A progress bar on stderr: `what [#####     ] done/total`.
pub fn progress_bar(what: &str, done: usize, total: usize) {
    let width = 30;
    let filled = done * width / total.max(1);
    progress(format_args!("{what} [{}{}] {done}/{total}", "#".repeat(filled), " ".repeat(width - filled)));
}

/// A progress line on stderr, redrawn in place on a terminal. Redirected to a file or a pipe
/// (a script, CI), the carriage returns made one line of hundreds there, so nothing is written.
pub fn progress(line: std::fmt::Arguments) {
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() {
        eprint!("\r{line}");
    }
}

/// Ends the progress line: a newline on a terminal, nothing elsewhere.
pub fn progress_end() {
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() {
        eprintln!();
    }
}

/// An ENC cell from the chart cache, what its reader skipped told on stderr as
/// `lookout: note: …` (stdout stays for the answer).
pub(crate) fn open_enc(path: &std::path::Path) -> anyhow::Result<std::sync::Arc<lookout::core::enc::Cell>> {
    use anyhow::Context;
    let cell = lookout::core::enc::cache::open(path).with_context(|| format!("reading the ENC {}", path.display()))?;
    for n in &cell.notes {
        eprintln!("lookout: note: {n}");
    }
    Ok(cell)
}
