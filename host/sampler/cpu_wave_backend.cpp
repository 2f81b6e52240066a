// cpu_wave_backend.cpp — CpuWaveBackend (kdar/wave_backend.h): the CPU reference
// loops of cpu_reference/kdtree/ over a wave, in place.
#include "kdar/wave_backend.h"

#include "cpu_reference/kdtree/kd_wave.h"
#include "sampler/stage1.h"

namespace kdar {

void CpuWaveBackend::build(kd::Wave& w) { kd::buildAll(w); }
kd::RoundStats CpuWaveBackend::rounds(kd::Wave& w) { return kd::runRounds(w, sampler::makeEval(f_)); }
void CpuWaveBackend::noise(kd::Wave& w) { kd::noiseAll(w); }
void CpuWaveBackend::splat(kd::Wave& w) { kd::splatAll(w); }

}  // namespace kdar
