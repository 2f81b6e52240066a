// subspace_exchange.h — how the workers of one distributed kd-tree render
// (MPI ranks: host/scaleout/) meet. After stage 1 the subspaces are
// independent (paper §5): every worker computes the same plan, runs the share
// the balancer gives it, and worker 0 folds every share in subspace order, so
// the image is bitwise that of one process (docs/scale-out.md).
//
// The exchange only moves bytes; what they mean is the sampler's business
// (sampler/subspace_image.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace kdar {

class SubspaceExchange {
public:
    virtual ~SubspaceExchange() = default;
    virtual int workers() const = 0;
    virtual int self() const = 0;  // 0 folds the image
    virtual std::string workerName(int worker) const { return "worker " + std::to_string(worker); }

    // Collective, once per render, when this worker has its plan: returns when
    // every worker has one, throws kdar::Error when another failed before (its
    // own message is printed where it failed) or when the workers' plans differ
    // (`fingerprint`: a hash of this worker's stage 1). `shares[w]` are the
    // subspaces worker w runs, the same on every worker.
    virtual void ready(const std::vector<std::vector<std::uint32_t>>& shares, std::uint64_t fingerprint) = 0;
    // Worker != 0, once: its packed share.
    virtual void send(const std::vector<std::uint8_t>& share) = 0;
    // Worker 0, once: every other worker's share, in arrival order.
    virtual void receive(const std::function<void(int worker, std::vector<std::uint8_t>&& share)>& onShare) = 0;
    // Worker 0, after receive(): the bytes received in all.
    virtual std::uint64_t bytesReceived() const = 0;
    // The device this worker's waves run on, for its messages.
    virtual void setDevice(const std::string& /*name*/) {}
};

}  // namespace kdar
