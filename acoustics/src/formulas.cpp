#include "shoal/acoustics/formulas.hpp"

#include <algorithm>
#include <cmath>

namespace shoal::acoustics {

double MackenzieSoundSpeedMps(double t, double s, double d) {
  const double ds = s - 35.0;
  return 1448.96 + 4.591 * t - 5.304e-2 * t * t + 2.374e-4 * t * t * t + 1.340 * ds + 1.630e-2 * d +
         1.675e-7 * d * d - 1.025e-2 * t * ds - 7.139e-13 * t * d * d * d;
}

double ThorpAbsorptionDbPerKm(double f) {
  const double f2 = f * f;
  if (f < 0.4) return 0.002 + 0.11 * f2 / (1.0 + f2) + 0.011 * f2;
  return 0.11 * f2 / (1.0 + f2) + 44.0 * f2 / (4100.0 + f2) + 2.75e-4 * f2 + 0.003;
}

double TransmissionLossDb(double range_m, double f_khz, double k) {
  const double d = std::max(range_m, 1.0);
  return k * 10.0 * std::log10(d) + ThorpAbsorptionDbPerKm(f_khz) * d / 1000.0;
}

double NoiseTurbulenceDb(double f) { return 17.0 - 30.0 * std::log10(f); }

double NoiseShippingDb(double f, double s) {
  return 40.0 + 20.0 * (s - 0.5) + 26.0 * std::log10(f) - 60.0 * std::log10(f + 0.03);
}

double NoiseWindDb(double f, double w) {
  return 50.0 + 7.5 * std::sqrt(w) + 20.0 * std::log10(f) - 40.0 * std::log10(f + 0.4);
}

double NoiseThermalDb(double f) { return -15.0 + 20.0 * std::log10(f); }

double NoiseSpectralDensityDb(double f, double s, double w) {
  const double p = DbToLinear(NoiseTurbulenceDb(f)) + DbToLinear(NoiseShippingDb(f, s)) +
                   DbToLinear(NoiseWindDb(f, w)) + DbToLinear(NoiseThermalDb(f));
  return 10.0 * std::log10(p);
}

double NoiseLevelDb(double f, double b_khz, double s, double w) {
  return NoiseSpectralDensityDb(f, s, w) + 10.0 * std::log10(b_khz * 1000.0);
}

double SourceLevelDbFromPowerW(double power_w) { return 170.8 + 10.0 * std::log10(power_w); }

double EbN0Db(double snr_db, double bandwidth_hz, double bitrate_bps) {
  return snr_db + 10.0 * std::log10(bandwidth_hz / bitrate_bps);
}

double BitErrorProbability(Modulation m, bool rayleigh, double g) {
  g = std::max(g, 0.0);
  switch (m) {
    case Modulation::kBfsk:
      return rayleigh ? 1.0 / (2.0 + g) : 0.5 * std::exp(-0.5 * g);
    case Modulation::kBpsk:
      return rayleigh ? 0.5 * (1.0 - std::sqrt(g / (1.0 + g))) : 0.5 * std::erfc(std::sqrt(g));
  }
  return 0.5;
}

double PacketErrorRate(double pb, std::int64_t bits) {
  pb = std::clamp(pb, 0.0, 1.0);
  if (pb >= 1.0) return 1.0;
  return -std::expm1(static_cast<double>(bits) * std::log1p(-pb));
}

}  // namespace shoal::acoustics
