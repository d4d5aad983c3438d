//! `inbetween completions SHELL` and `inbetween man`: the command line described for the
//! shell and for `man`, generated from the same clap definition the binary parses
//! ([`super::Cli`]), so they cannot drift from the flags (clap_complete, clap_mangen; as
//! ripgrep ships them). `inbetween schema`: the scene file (or the golden manifest) described
//! for editors, as a JSON Schema ([`crate::scene::schema`], [`crate::golden::schema`]).

use std::io::Write;

use clap::CommandFactory;

use super::{Cli, CliError};

/// `inbetween completions`'s argument.
#[derive(Debug, clap::Args)]
pub struct CompletionsArgs {
    /// The shell: bash, zsh, fish, powershell or elvish.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// Writes the completion script of `shell` to `out`.
///
/// # Errors
///
/// Write errors of `out`.
pub fn completions(args: &CompletionsArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let mut command = Cli::command();
    clap_complete::generate(args.shell, &mut command, "inbetween", out);
    Ok(out.flush()?)
}

/// Writes the man page (roff) to `out`: clap_mangen's title, name, synopsis, description and
/// options of the whole command line, then (instead of its list of separate pages per command,
/// which are not shipped) a section per command with its arguments and flags, as `inbetween
/// help COMMAND` shows them, and the version.
///
/// # Errors
///
/// Write errors of `out`.
pub fn man(out: &mut dyn Write) -> Result<(), CliError> {
    let command = Cli::command();
    let page = clap_mangen::Man::new(command.clone());
    page.render_title(out)?;
    page.render_name_section(out)?;
    page.render_synopsis_section(out)?;
    page.render_description_section(out)?;
    page.render_options_section(out)?;
    for sub in command.get_subcommands() {
        command_section(sub, &format!("inbetween {}", sub.get_name()), out)?;
        for action in sub.get_subcommands() {
            let name = format!("inbetween {} {}", sub.get_name(), action.get_name());
            command_section(action, &name, out)?;
        }
    }
    page.render_version_section(out)?;
    Ok(())
}

/// One command's section: its description, then each argument and flag with its help.
fn command_section(c: &clap::Command, name: &str, out: &mut dyn Write) -> Result<(), CliError> {
    writeln!(out, ".SH \"{}\"", roff(&name.to_uppercase()))?;
    if let Some(about) = c.get_long_about().or(c.get_about()) {
        for paragraph in about.to_string().split("\n\n") {
            writeln!(out, ".PP\n{}", roff(paragraph))?;
        }
    }
    for arg in c.get_arguments().filter(|a| !a.is_hide_set()) {
        let id = arg.get_id().as_str();
        if id == "help" || id == "version" {
            continue;
        }
        let values = arg
            .get_value_names()
            .map(|v| {
                v.iter()
                    .map(|n| format!(" \\fI{}\\fR", roff(n)))
                    .collect::<String>()
            })
            .unwrap_or_default();
        let head = match (arg.get_long(), arg.get_short()) {
            (Some(l), _) if arg.get_action().takes_values() => {
                format!("\\fB\\-\\-{}\\fR{values}", roff(l))
            }
            (Some(l), _) => format!("\\fB\\-\\-{}\\fR", roff(l)),
            (None, Some(s)) => format!("\\fB\\-{s}\\fR{values}"),
            (None, None) => format!("\\fI{}\\fR", roff(&id.to_uppercase())),
        };
        writeln!(out, ".TP\n{head}")?;
        let mut text = arg
            .get_long_help()
            .or(arg.get_help())
            .map(|h| h.to_string())
            .unwrap_or_default();
        let possible: Vec<String> = arg
            .get_possible_values()
            .iter()
            .map(|v| v.get_name().to_owned())
            .collect();
        if !possible.is_empty() && arg.get_action().takes_values() {
            text.push_str(&format!(" Values: {}.", possible.join(", ")));
        }
        let defaults: Vec<String> = arg
            .get_default_values()
            .iter()
            .map(|v| v.to_string_lossy().into_owned())
            .collect();
        if !defaults.is_empty() && arg.get_action().takes_values() {
            text.push_str(&format!(" Default: {}.", defaults.join(",")));
        }
        writeln!(out, "{}", roff(text.trim()))?;
    }
    Ok(())
}

/// `text` safe in roff: backslashes escaped, hyphens as minus signs, no line starting with a
/// control character.
fn roff(text: &str) -> String {
    let escaped = text.replace('\\', "\\e").replace('-', "\\-");
    escaped
        .lines()
        .map(|l| {
            let l = l.trim_start();
            if l.starts_with('.') || l.starts_with('\'') {
                format!("\\&{l}")
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `inbetween schema`'s flags.
#[derive(Debug, clap::Args)]
pub struct SchemaArgs {
    /// The golden manifest's schema (docs/golden-manifest.schema.json) instead of the scene
    /// file's (docs/inbetween.schema.json).
    #[arg(long)]
    pub manifest: bool,
}

/// Writes the JSON Schema of the scene file (or of the golden manifest) to `out`: the text of
/// the shipped `docs/*.schema.json`.
///
/// # Errors
///
/// Write errors of `out`; [`CliError::Failed`] if the compiled-in reference does not parse.
pub fn schema(args: &SchemaArgs, out: &mut dyn Write) -> Result<(), CliError> {
    let schema = if args.manifest {
        crate::golden::schema::manifest_schema()
    } else {
        crate::scene::schema::scene_schema()
    }
    .map_err(|e| CliError::Failed(e.to_string()))?;
    out.write_all(crate::scene::schema::to_text(&schema).as_bytes())?;
    Ok(out.flush()?)
}
