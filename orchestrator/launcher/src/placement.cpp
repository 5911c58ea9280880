#include "shoal/launcher/placement.hpp"

#include <set>
#include <stdexcept>

#include "shoal/launcher/controller_command.hpp"

namespace shoal::launcher {
namespace {

std::map<std::string, std::string> TemplateValues(const runtime::Scenario& s, const std::string& host,
                                                  const std::string& name, const std::string& cmd) {
  const runtime::HostSpec h = HostSettings(s, host);
  return {{"host", ShellQuote(host)},
          {"cmd", ShellQuote(cmd)},
          {"cmd_quoted", ShellQuote(ShellQuote(cmd))},
          {"workdir", ShellQuote(h.workdir.empty() ? "." : h.workdir)},
          {"bin_dir", ShellQuote(h.bin_dir)},
          {"name", ShellQuote(name)}};
}

}  // namespace

void ApplyPlacement(const runtime::Scenario& s, std::vector<NodeSpec>* specs) {
  std::set<std::string> names;
  for (const auto& n : *specs) names.insert(n.name);
  const auto placement = s.root.OptionalChild("placement");
  for (const auto& [node, host] : s.placement) {
    if (!names.count(node)) {
      std::string known;
      for (const auto& n : *specs) known += (known.empty() ? "" : ", ") + n.name;
      const std::string why = "is not a node of this run (nodes: " + known + ")";
      if (placement && placement->Has(node)) placement->Fail(node, why);
      throw runtime::ConfigError("--place " + node + ": " + why);
    }
  }
  // Explicit placements first, then controllers follow their vehicles.
  for (auto& n : *specs) {
    if (auto it = s.placement.find(n.name); it != s.placement.end()) {
      if (n.kind == "external-controller" && !it->second.empty()) {
        const std::string why = "is an external controller: its command runs on the launcher's host (start the "
                                "remote part from the command itself, e.g. with ssh)";
        if (placement && placement->Has(n.name)) placement->Fail(n.name, why);
        throw runtime::ConfigError("--place " + n.name + ": " + why);
      }
      n.host = it->second;
    }
    if (n.kind == "external-controller") n.host.clear();  // started here (external_controllers.hpp)
  }
  for (auto& n : *specs) {
    if (n.follows.empty() || s.placement.count(n.name)) continue;
    for (const auto& v : *specs) {
      if (v.name == n.follows) n.host = v.host;
    }
  }
  const auto hosts = RemoteHosts(*specs);
  for (const auto& [host, spec] : s.hosts) {
    bool used = false;
    for (const auto& h : hosts) used = used || h == host;
    if (!used) {
      s.root.Child("hosts").Fail(host, "no node of this run is placed on host '" + host +
                                           "' (a misspelt host name?)");
    }
  }
}

std::vector<std::string> RemoteHosts(const std::vector<NodeSpec>& specs) {
  std::vector<std::string> out;
  for (const auto& n : specs) {
    if (n.host.empty()) continue;
    bool seen = false;
    for (const auto& h : out) seen = seen || h == n.host;
    if (!seen) out.push_back(n.host);
  }
  return out;
}

runtime::HostSpec HostSettings(const runtime::Scenario& s, const std::string& host) {
  runtime::HostSpec h;
  if (auto it = s.hosts.find(host); it != s.hosts.end()) h = it->second;
  if (h.remote_shell.empty()) h.remote_shell = s.remote_shell;
  return h;
}

std::string BinDirFor(const runtime::Scenario& s, const std::string& host, const std::string& local_bin_dir) {
  if (host.empty()) return local_bin_dir;
  const runtime::HostSpec h = HostSettings(s, host);
  return h.bin_dir.empty() ? local_bin_dir : h.bin_dir;
}

std::string RemoteCommandLine(const runtime::HostSpec& h, const std::vector<std::string>& argv) {
  std::string line;
  if (!h.workdir.empty()) line = "cd " + ShellQuote(h.workdir) + " && ";
  line += "exec";
  if (!h.env.empty()) {
    line += " env";
    for (const auto& [k, v] : h.env) line += " " + ShellQuote(k + "=" + v);
  }
  for (const auto& a : argv) line += " " + ShellQuote(a);
  return line;
}

std::vector<std::string> RemoteArgv(const runtime::Scenario& s, const std::string& host, const std::string& name,
                                    const std::vector<std::string>& argv) {
  const runtime::HostSpec h = HostSettings(s, host);
  const std::string what = s.hosts.count(host) && !s.hosts.at(host).remote_shell.empty()
                               ? "hosts." + host + ".remote_shell"
                               : "orchestrator.remote_shell";
  const std::string line = ExpandTemplate(h.remote_shell, TemplateValues(s, host, name, RemoteCommandLine(h, argv)), what);
  // exec: the launcher's child is the remote shell itself (its exit is the node's).
  return {"/bin/sh", "-c", "exec " + line};
}

void ValidateRemoteShells(const runtime::Scenario& s) {
  const auto check = [&](const std::string& host, const runtime::ConfigNode& where) {
    try {
      RemoteArgv(s, host, "node", {"/bin/true"});
    } catch (const std::invalid_argument& e) {
      where.Fail("remote_shell", e.what());
    }
  };
  try {
    RemoteArgv(s, "", "node", {"/bin/true"});
  } catch (const std::invalid_argument& e) {
    if (auto o = s.root.OptionalChild("orchestrator"); o && o->Has("remote_shell") && s.remote_shell == o->String("remote_shell")) {
      check("", *o);
    }
    throw runtime::ConfigError(std::string("--remote-shell: ") + e.what());
  }
  for (const auto& [host, spec] : s.hosts) {
    if (!spec.remote_shell.empty()) check(host, s.root.Child("hosts").Child(host));
  }
}

}  // namespace shoal::launcher
