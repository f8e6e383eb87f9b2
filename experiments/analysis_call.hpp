// Calling the Python analysis (analysis/*.py) from the tool: duet reproduce
// writes its tables and figures with report.py, duet study its regime report
// with regimes.py.
#pragma once

#include <string>
#include <vector>

namespace duet {

/// The path of analysis/<script>: $DUET_ANALYSIS's folder if set (it names
/// report.py), else the installed copy beside the binary, else the source
/// tree this binary was built from.
std::string analysis_script(const std::string& script);

/// Runs `<python> <script> <args...>` with its output on stderr and echoes
/// the command line after `who`.  Returns "" on success, else how it failed
/// ("exited with status 1", ...).  The interpreter is $DUET_PYTHON, else
/// /usr/bin/python3 (Debian's numpy and matplotlib), else python3.
/// `echo`: print the command line first (a bad-input error of the script is
/// then no longer one line, so duet report does not).
std::string run_analysis(const std::string& script, const std::vector<std::string>& args, const std::string& who,
                         bool echo = true);

}  // namespace duet
