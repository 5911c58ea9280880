// The port map and the bus flags: the test vectors of docs/PROTOCOL.md
// ("Ports") are read from the document itself, so the docs, the C header
// every C/C++ client includes (shoal/runtime/ports.h) and the bus agree.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "shoal/launcher/channels.hpp"
#include "shoal/runtime/bus.hpp"
#include "shoal/runtime/node_main.hpp"
#include "shoal/world/random.hpp"

namespace shoal {
namespace {

struct Vector {
  std::string channel;
  std::uint64_t hash{0};
  int base{0};
  int port{0};
};

// Rows "| `channel` | `hex` | base | port |" between the port-vectors markers.
std::vector<Vector> DocVectors() {
  std::ifstream in(std::string(SHOAL_SOURCE_DIR) + "/docs/PROTOCOL.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string doc = ss.str();
  const auto begin = doc.find("<!-- port-vectors -->");
  const auto end = doc.find("<!-- /port-vectors -->");
  std::vector<Vector> out;
  if (begin == std::string::npos || end == std::string::npos) return out;
  const std::string table = doc.substr(begin, end - begin);
  const std::regex row(R"re(\| `([^`]*)` \| `([0-9a-f]{16})` \| ([0-9]+) \| ([0-9]+) \|)re");
  for (std::sregex_iterator it(table.begin(), table.end(), row), e; it != e; ++it) {
    out.push_back({(*it)[1], std::stoull((*it)[2], nullptr, 16), std::stoi((*it)[3]), std::stoi((*it)[4])});
  }
  return out;
}

TEST(Ports, TheDocumentedVectorsHold) {
  const auto vectors = DocVectors();
  ASSERT_GE(vectors.size(), 10u) << "docs/PROTOCOL.md lost its port-vectors table";
  for (const auto& v : vectors) {
    EXPECT_EQ(shoal_fnv1a64(v.channel.data(), v.channel.size()), v.hash) << v.channel;
    EXPECT_EQ(world::HashName(v.channel), v.hash) << v.channel;  // the RNG keys use the same function
    EXPECT_EQ(v.base + runtime::PortOffsetFor(v.channel), v.port) << v.channel << " at base " << v.base;
  }
}

TEST(Ports, StandardFnv1a64) {
  // The FNV reference vectors (isthe.com/chongo/tech/comp/fnv): a wrong
  // offset basis (a digit short, as Shoal once had) fails the empty string.
  EXPECT_EQ(shoal_fnv1a64("", 0), 0xcbf29ce484222325ULL);
  EXPECT_EQ(shoal_fnv1a64("a", 1), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(shoal_fnv1a64("foobar", 6), 0x85944171f73967e8ULL);
  static_assert(world::HashName("a") == 0xaf63dc4c8601ec8cULL, "constexpr in C++");
}

runtime::BusConfig FromFlags(std::vector<std::string> flags) {
  std::vector<char*> argv = {const_cast<char*>("node")};
  for (auto& f : flags) argv.push_back(f.data());
  return runtime::BusConfigFromArgs(runtime::Args(static_cast<int>(argv.size()), argv.data()));
}

TEST(SingleUrl, OneUrlCarriesEveryChannel) {
  const auto c = FromFlags({"--lcm-url", "udpm://239.255.76.68:7700?ttl=1"});
  EXPECT_TRUE(c.single_url());
  EXPECT_EQ(c.group, "239.255.76.68");
  EXPECT_EQ(c.base_port, 7700);
  EXPECT_EQ(c.ttl, 1);
  EXPECT_EQ(c.PortCount(), 1);
  runtime::Bus bus(c);
  for (const char* ch : {"SHOAL_GRANT", "SHOAL_DONE", "tethys.STATE", "tethys.COMMAND"}) {
    EXPECT_EQ(bus.UrlForOffset(runtime::PortOffsetFor(ch)), "udpm://239.255.76.68:7700?ttl=1") << ch;
  }
  // The launcher hands the same flags to every node.
  const auto argv = runtime::BusFlagArgs(c);
  EXPECT_EQ(argv, (std::vector<std::string>{"--lcm-url", "udpm://239.255.76.68:7700?ttl=1"}));
  EXPECT_EQ(FromFlags(argv).url, c.url);
  // Without --lcm-url: the block of 129 ports.
  const auto ports = FromFlags({"--lcm-port", "7700"});
  EXPECT_FALSE(ports.single_url());
  EXPECT_EQ(ports.PortCount(), 129);
  EXPECT_EQ(runtime::BusFlagArgs(ports),
            (std::vector<std::string>{"--lcm-group", "239.255.76.67", "--lcm-port", "7700", "--lcm-ttl", "0"}));
}

// A node given --lcm-url is pinned to its run like one given the port map
// (it once returned before reading --run-id), and an embedded run keeps the
// URL for the external controllers it bridges (docs/CONTROLLER.md).
TEST(SingleUrl, TheUrlKeepsTheRunIdAndServesEmbeddedBridges) {
  const auto c = FromFlags({"--lcm-url", "udpm://239.255.76.67:7667?ttl=0", "--run-id", "r1"});
  EXPECT_EQ(c.run_id, "r1");
  const auto e = FromFlags({"--lcm-url", "udpm://239.255.76.67:7667?ttl=0", "--embedded"});
  EXPECT_TRUE(e.embedded);
  EXPECT_FALSE(e.single_url());  // the in-process bus has no wire
  EXPECT_EQ(e.url, "udpm://239.255.76.67:7667?ttl=0");
}

TEST(SingleUrl, BadUrlsAreRejectedWithTheReason) {
  auto why = [](std::vector<std::string> flags) {
    try {
      FromFlags(std::move(flags));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(why({"--lcm-url", "memq://"}).find("udpm only"), std::string::npos);
  EXPECT_NE(why({"--lcm-url", "udpm://239.255.76.67"}).find("no port"), std::string::npos);
  EXPECT_NE(why({"--lcm-url", "udpm://10.0.0.1:7667"}).find("not an IPv4 multicast group"), std::string::npos);
  EXPECT_NE(why({"--lcm-url", "udpm://239.255.76.67:80"}).find("not in [1024, 65535]"), std::string::npos);
  EXPECT_NE(why({"--lcm-url", "udpm://239.255.76.67:7667?ttl=33"}).find("ttl must be an integer in [0, 32]"), std::string::npos);
  EXPECT_NE(why({"--lcm-url", "udpm://239.255.76.67:7667?tll=0"}).find("unknown option 'tll'"), std::string::npos);
  EXPECT_NE(why({"--lcm-url", "udpm://239.255.76.67:7667", "--lcm-port", "7000"}).find("give it alone"),
            std::string::npos);
  EXPECT_EQ(why({"--lcm-url", "udpm://239.255.76.67:7667", "--embedded"}), "accepted");  // the external controllers' URL
  EXPECT_EQ(why({"--lcm-url", "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=2097152"}), "accepted");
}

TEST(Channels, EveryClientChannelWithItsUrl) {
  const runtime::Scenario hb = runtime::LoadScenario(std::string(SHOAL_SOURCE_DIR) + "/scenarios/hotbunk.yaml");
  runtime::BusConfig bus;
  EXPECT_EQ(launcher::ClientChannels(hb, bus, "").size(), 2u + 2u * 3u);  // RUN_END, ABORT, STATE/COMMAND/CLAMPS of sv and rv
  EXPECT_EQ(launcher::ClientChannels(hb, bus, "rv").size(), 5u);
  const runtime::Scenario s = runtime::LoadScenario(std::string(SHOAL_SOURCE_DIR) + "/scenarios/yoyo.yaml");
  const auto tethys = launcher::ClientChannels(s, bus, "tethys");
  ASSERT_EQ(tethys.size(), 5u);
  EXPECT_EQ(tethys[0].url, "udpm://239.255.76.67:7667?ttl=0");  // SHOAL_RUN_END
  EXPECT_EQ(tethys[2].channel, "tethys.STATE");
  EXPECT_EQ(tethys[2].url, "udpm://239.255.76.67:7729?ttl=0");  // the documented vector
  EXPECT_EQ(tethys[3].url, "udpm://239.255.76.67:7756?ttl=0");
  const std::string json = launcher::ChannelsJson(s, bus, tethys);
  EXPECT_NE(json.find(R"("channel":"tethys.COMMAND","type":"shoal.vehicle_command_t")"), std::string::npos) << json;
  bus = FromFlags({"--lcm-url", "udpm://239.255.76.67:7667?ttl=0"});
  for (const auto& c : launcher::ClientChannels(hb, bus, "sv")) EXPECT_EQ(c.url, bus.url) << c.channel;
  EXPECT_THROW(launcher::ClientChannels(hb, bus, "nemo"), runtime::ConfigError);
}

}  // namespace
}  // namespace shoal
