//! Command definitions and dispatch.

mod data;
mod decide;
mod eval;
mod plot;
mod train;
mod tune;
mod world;

use clap::{Parser, Subcommand};

/// Object-goal navigation with a Spatial Relational Graph and GCN region embeddings.
///
/// The usual path from nothing to a model:
///   srgnav generate --count 40 --out-dir runs/houses
///   srgnav trajectories --scenes runs/houses -o runs/trajectories.jsonl
///   srgnav srg --scenes runs/houses --trajectories runs/trajectories.jsonl -o runs/srg.json
///   srgnav train --srg runs/srg.json --trajectories runs/trajectories.jsonl -o runs/model.json
#[derive(Parser, Debug)]
#[command(name = "srgnav", version, verbatim_doc_comment)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    ImportMp3d(data::ImportMp3d),
    ImportHm3dsem(data::ImportHm3dsem),
    Generate(data::Generate),
    Trajectories(data::Trajectories),
    Srg(data::LearnSrg),
    #[cfg(feature = "train")]
    Train(train::Train),
    #[cfg(feature = "train")]
    TrainRcn(train::TrainRcn),
    Tune(tune::Tune),
    Estimate(decide::EstimateCmd),
    Rank(decide::RankCmd),
    Eval(eval::Eval),
    SimServe(world::SimServe),
    Episodes(world::Episodes),
    RunEpisodes(world::RunEpisodes),
    Summarize(world::Summarize),
    PlotEpisode(world::PlotEpisode),
    PlotScene(world::PlotScene),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::ImportMp3d(c) => c.run(),
        Command::ImportHm3dsem(c) => c.run(),
        Command::Generate(c) => c.run(),
        Command::Trajectories(c) => c.run(),
        Command::Srg(c) => c.run(),
        #[cfg(feature = "train")]
        Command::Train(c) => c.run(),
        #[cfg(feature = "train")]
        Command::TrainRcn(c) => c.run(),
        Command::Tune(c) => c.run(),
        Command::Estimate(c) => c.run(),
        Command::Rank(c) => c.run(),
        Command::Eval(c) => c.run(),
        Command::SimServe(c) => c.run(),
        Command::Episodes(c) => c.run(),
        Command::RunEpisodes(c) => c.run(),
        Command::Summarize(c) => c.run(),
        Command::PlotEpisode(c) => c.run(),
        Command::PlotScene(c) => c.run(),
    }
}
