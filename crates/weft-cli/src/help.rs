//! `weft --help` lists every command, nested ones included, generated from the clap tree
//! so that a new subcommand appears without editing this file.

use clap::Command;

/// `cmd` with an "All commands" list after its help.
pub fn with_command_list(cmd: Command) -> Command {
    let mut lines = Vec::new();
    collect(&cmd, cmd.get_name(), &mut lines);
    let width = lines.iter().map(|(name, _)| name.len()).max().unwrap_or(0);
    let mut text = String::from("All commands (each has --help):\n");
    for (name, about) in &lines {
        text.push_str(&format!("  {name:width$}  {about}\n"));
    }
    cmd.after_help(text)
}

fn collect(cmd: &Command, prefix: &str, lines: &mut Vec<(String, String)>) {
    for sub in cmd.get_subcommands() {
        let name = format!("{prefix} {}", sub.get_name());
        // The first line of the doc comment: a short summary.
        let about = sub
            .get_about()
            .map(|a| a.to_string())
            .unwrap_or_default()
            .lines()
            .next()
            .unwrap_or("")
            .to_owned();
        lines.push((name.clone(), about));
        collect(sub, &name, lines);
    }
}
