#pragma once
// Where the nodes of a run go and how each is started there
// (docs/MULTIHOST.md). Every node kind can be placed: a vehicle, its
// controller (which follows its vehicle unless placed itself), acoustics,
// the environment server, a test participant. The orchestrator and the
// recorder always run on the launcher's host: the recorder is the launcher
// itself (it writes the run directory), and the orchestrator is the
// launcher's child, so that its report and the launcher's abort path need
// no network.
//
// A node on another host is started by the remote-shell template
// (orchestrator.remote_shell, or hosts.<host>.remote_shell), run as
// `/bin/sh -c 'exec TEMPLATE'` after its placeholders are replaced by
// shell-quoted values:
//   {host}        the host name as the placement gives it
//   {cmd}         the node's whole command line, as one word: for a remote
//                 shell that runs it (`ssh {host} {cmd}`, `... sh -c {cmd}`)
//   {cmd_quoted}  {cmd} quoted once more, for a word a remote shell parses
//                 again (`ssh {host} bash -lc {cmd_quoted}`)
//   {workdir}     hosts.<host>.workdir ("." when unset)
//   {bin_dir}     where the node executables are on that host
//   {name}        the node's name (e.g. a Slurm job name)
// The command line is `cd WORKDIR && exec env NAME=value ... BIN_DIR/node ARGS`
// (the cd only with a workdir, env only with hosts.<host>.env).
#include <string>
#include <vector>

#include "shoal/launcher/nodes.hpp"
#include "shoal/runtime/scenario.hpp"

namespace shoal::launcher {

// Applies the scenario's `placement:` to the specs (a controller follows its
// vehicle unless placed itself); a placement or `hosts:` entry naming no
// node or no host in use is a ConfigError naming the key.
void ApplyPlacement(const runtime::Scenario& s, std::vector<NodeSpec>* specs);

// The hosts other than the launcher's, in the order nodes use them.
std::vector<std::string> RemoteHosts(const std::vector<NodeSpec>& specs);

// The launch settings of a host (an empty HostSpec when `hosts:` has none);
// remote_shell resolved to the scenario's default.
runtime::HostSpec HostSettings(const runtime::Scenario& s, const std::string& host);

// The executable directory of a host: hosts.<host>.bin_dir or the launcher's.
std::string BinDirFor(const runtime::Scenario& s, const std::string& host, const std::string& local_bin_dir);

// `cd W && exec env K=V ... argv...`, every word quoted for /bin/sh.
std::string RemoteCommandLine(const runtime::HostSpec& h, const std::vector<std::string>& argv);

// The argv the launcher starts for `argv` (its first word an absolute
// executable path on that host) on `host` under node name `name`:
// /bin/sh -c 'exec <template expanded>'. Throws std::invalid_argument on a
// bad template (an unknown placeholder, an unmatched brace).
std::vector<std::string> RemoteArgv(const runtime::Scenario& s, const std::string& host, const std::string& name,
                                    const std::vector<std::string>& argv);

// Checks every template of the scenario (ConfigError naming the key).
void ValidateRemoteShells(const runtime::Scenario& s);

}  // namespace shoal::launcher
