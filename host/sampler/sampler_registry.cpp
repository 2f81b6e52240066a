// sampler_registry.cpp — the samplers by command-line name (kdar/sampler.h).

#include "kdar/error.h"
#include "kdar/sampler.h"

namespace kdar {

const std::vector<std::string>& samplerNames() {
    static const std::vector<std::string> names = {"kdtree", "random", "sobol", "stratified", "mitchell", "mdas"};
    return names;
}

SamplerRenderFn samplerByName(const std::string& name) {
    if (name == "kdtree") return [](const Integrand& f, const SamplerSettings& s) { return renderKdTree(f, s); };
    if (name == "random") return renderRandom;
    if (name == "sobol") return renderSobol;
    if (name == "stratified") return renderStratified;
    if (name == "mitchell") return renderMitchell;
    if (name == "mdas") return renderMdas;
    std::string list;
    for (const std::string& n : samplerNames()) list += (list.empty() ? "" : ", ") + n;
    throw Error("unknown sampler '" + name + "' (" + list + ")");
}

}  // namespace kdar
