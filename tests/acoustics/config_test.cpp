// YAML loaders: a full section round-trips; every bad-input class is an error
// naming the file, the line, the key and the reason.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>

#include "shoal/acoustics/config.hpp"

namespace shoal::acoustics {
namespace {

using runtime::ConfigError;

ChannelParams LoadC(const std::string& yaml) { return LoadChannelParams(YAML::Load(yaml), "scn.yaml"); }
ModemParams LoadM(const std::string& yaml) { return LoadModemParams(YAML::Load(yaml), "scn.yaml", "vehicles[0].modem"); }

// Runs f, expects a ConfigError whose message contains every part.
template <typename F>
void ExpectError(F f, std::initializer_list<const char*> parts) {
  try {
    f();
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
  }
}

TEST(Config, FullSectionsLoad) {
  const ChannelParams c = LoadC(R"(
sound_speed:
  model: mackenzie
  profile:
    - {depth_m: 0, temperature_degc: 14.0, salinity_psu: 33.6}
    - {depth_m: 300, temperature_degc: 8.0, salinity_psu: 34.2}
max_range_m: 2000
spreading_k: 1.6
noise: {shipping_activity: 0.2, wind_speed_mps: 8}
excess_loss_db: 3
fading: false
capture_margin_db: 6
dat: {turnaround_s: 0.25, range_resolution_m: 0.5, range_stddev_m: 0.2, frame_bits: 24}
rng_key: chan
)");
  EXPECT_EQ(c.sound_speed.model, SoundSpeedModel::kMackenzie);
  ASSERT_EQ(c.sound_speed.profile.size(), 2u);
  EXPECT_DOUBLE_EQ(c.sound_speed.profile[1].temperature_degc, 8.0);
  EXPECT_DOUBLE_EQ(c.max_range_m, 2000.0);
  EXPECT_DOUBLE_EQ(c.noise.wind_speed_mps, 8.0);
  EXPECT_FALSE(c.fading);
  EXPECT_DOUBLE_EQ(c.dat.turnaround_s, 0.25);
  EXPECT_EQ(c.dat.frame_bits, 24);
  EXPECT_DOUBLE_EQ(c.dat.azimuth_stddev_rad, DatParams{}.azimuth_stddev_rad);  // default kept
  EXPECT_EQ(c.rng_key, "chan");

  const ChannelParams defaults = LoadC("{}");
  EXPECT_DOUBLE_EQ(defaults.max_range_m, 2500.0);
  EXPECT_DOUBLE_EQ(defaults.dat.turnaround_s, 0.3);

  const ModemParams m = LoadM(R"(
address: 3
bitrate_bps: 5400
max_frame_bytes: 256
min_frame_bytes: 8
power_w: 10
modulation: bpsk
half_duplex: true
)");
  EXPECT_EQ(m.address, 3);
  EXPECT_DOUBLE_EQ(m.bitrate_bps, 5400.0);
  EXPECT_NEAR(m.source_level_db, 180.8, 1e-12);
  EXPECT_EQ(m.modulation, Modulation::kBpsk);
}

TEST(Config, UnknownKey) {
  ExpectError([] { LoadC("max_range_m: 100\nmax_rnage_m: 200\n"); },
              {"scn.yaml:2:", "acoustics.max_rnage_m", "unknown key"});
  ExpectError([] { LoadC("dat:\n  turnaround: 0.3\n"); }, {"scn.yaml:2:", "acoustics.dat.turnaround", "unknown key"});
  ExpectError([] { LoadM("address: 1\ncolor: red\n"); }, {"scn.yaml:2:", "vehicles[0].modem.color", "unknown key"});
}

TEST(Config, WrongType) {
  ExpectError([] { LoadC("max_range_m: far\n"); }, {"scn.yaml:1:", "acoustics.max_range_m", "must be a number"});
  ExpectError([] { LoadC("fading: sometimes\n"); }, {"scn.yaml:1:", "acoustics.fading", "true or false"});
  ExpectError([] { LoadM("address: 1.5\n"); }, {"scn.yaml:1:", "modem.address", "must be an integer"});
  ExpectError([] { LoadC("noise: 3\n"); }, {"acoustics.noise", "mapping"});
}

TEST(Config, OutOfRange) {
  ExpectError([] { LoadC("spreading_k: 3\n"); }, {"scn.yaml:1:", "acoustics.spreading_k", "out of range [1, 2]"});
  ExpectError([] { LoadC("dat: {range_stddev_m: -1}\n"); }, {"acoustics.dat.range_stddev_m", "out of range"});
  ExpectError([] { LoadM("address: -1\n"); }, {"modem.address", "out of range"});
  ExpectError([] { LoadM("address: 1\nbandwidth_khz: 80\ncenter_frequency_khz: 25\n"); },
              {"scn.yaml:2:", "modem.bandwidth_khz", "out of range"});
}

TEST(Config, MissingRequiredKey) {
  ExpectError([] { LoadM("bitrate_bps: 80\n"); }, {"scn.yaml:1:", "vehicles[0].modem.address", "required key is missing"});
  ExpectError([] { LoadC("sound_speed: {model: mackenzie}\n"); },
              {"acoustics.sound_speed.profile", "required key is missing"});
  ExpectError([] { LoadC("sound_speed:\n  model: mackenzie\n  profile:\n    - {depth_m: 0, salinity_psu: 35}\n"); },
              {"scn.yaml:4:", "profile[0].temperature_degc", "required key is missing"});
}

TEST(Config, BadChoice) {
  ExpectError([] { LoadM("address: 1\nmodulation: qpsk\n"); }, {"scn.yaml:2:", "modem.modulation", "not one of: bfsk, bpsk"});
  ExpectError([] { LoadC("sound_speed: {model: munk}\n"); }, {"acoustics.sound_speed.model", "not one of"});
}

TEST(Config, InconsistentFields) {
  ExpectError([] { LoadM("address: 1\nmax_frame_bytes: 16\nmin_frame_bytes: 32\n"); },
              {"scn.yaml:3:", "modem.min_frame_bytes", "out of range [0, 16]"});
  ExpectError([] { LoadM("address: 1\nsource_level_db: 185\npower_w: 10\n"); },
              {"scn.yaml:3:", "modem.power_w", "either source_level_db or power_w"});
  ExpectError([] { LoadC("sound_speed:\n  model: mackenzie\n  profile:\n    - {depth_m: 10, temperature_degc: 10, salinity_psu: 35}\n    - {depth_m: 5, temperature_degc: 10, salinity_psu: 35}\n"); },
              {"scn.yaml:5:", "profile[1].depth_m", "increase strictly"});
  ExpectError([] { LoadC("sound_speed: {model: constant, profile: []}\n"); },
              {"acoustics.sound_speed.profile", "only allowed with model: mackenzie"});
}

}  // namespace
}  // namespace shoal::acoustics
