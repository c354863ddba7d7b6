//! The working directory and its stack, as Soar's command line keeps them: `pwd`, `cd`,
//! `pushd`, `popd`, `dirs`, `ls`.
//!
//! The session never changes the process's directory (several sessions may share a process):
//! it keeps its own, through which `source` resolves a relative path. While a file is sourced
//! the working directory is the file's directory, and it comes back when the file is done, so
//! an agent laid out by VisualSoar (`pushd dir`, `source dir_source.soar`, `popd`) loads from
//! wherever it is sourced. The session's loader says what a directory is: the disk for a
//! [`crate::FileLoader`], the embedded tree for an [`crate::EmbeddedLoader`].

use std::path::Path;

use crate::session::{CommandError, Session};

impl Session {
    pub(crate) fn pwd(&mut self) -> Result<(), CommandError> {
        let shown = self.loader().show(self.working_directory().as_deref());
        self.reply(&format!("{shown}\n"));
        Ok(())
    }

    /// `cd DIR`; `cd` alone goes back to where the session started.
    pub(crate) fn cd(&mut self, directory: Option<&str>) -> Result<(), CommandError> {
        let target = match directory {
            Some(directory) => Some(self.resolve_directory("cd", directory)?),
            None => None,
        };
        self.set_working_directory(target);
        Ok(())
    }

    pub(crate) fn pushd(&mut self, directory: &str) -> Result<(), CommandError> {
        let target = self.resolve_directory("pushd", directory)?;
        let current = self.working_directory().unwrap_or_default();
        self.directory_stack.push(current);
        self.set_working_directory(Some(target));
        Ok(())
    }

    pub(crate) fn popd(&mut self) -> Result<(), CommandError> {
        let Some(previous) = self.directory_stack.pop() else {
            return Err(CommandError::Usage(
                "popd: the directory stack is empty; `pushd DIR` puts a directory on it".into(),
            ));
        };
        self.set_working_directory(Some(previous));
        Ok(())
    }

    pub(crate) fn dirs(&mut self) -> Result<(), CommandError> {
        let loader = self.loader();
        let mut shown = vec![loader.show(self.working_directory().as_deref())];
        for directory in self.directory_stack.iter().rev() {
            shown.push(loader.show(Some(directory)));
        }
        let text = format!("{}\n", shown.join(" "));
        self.reply(&text);
        Ok(())
    }

    pub(crate) fn ls(&mut self) -> Result<(), CommandError> {
        let names = self
            .loader()
            .list(self.working_directory().as_deref())
            .map_err(|problem| CommandError::Usage(format!("ls: {problem}")))?;
        let mut text = String::new();
        for name in &names {
            text.push_str(name);
            text.push('\n');
        }
        self.reply_data(serde_json::json!({ "entries": names }), text);
        Ok(())
    }

    fn resolve_directory(
        &self,
        command: &str,
        directory: &str,
    ) -> Result<std::path::PathBuf, CommandError> {
        self.loader()
            .directory(Path::new(directory), self.working_directory().as_deref())
            .map_err(|problem| CommandError::Usage(format!("{command}: {problem}")))
    }
}
