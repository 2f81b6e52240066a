// mpi_session.cpp — MpiSession and the MPI exchange (mpi_session.h) on Open
// MPI. The protocol of one render:
//   ready    every rank: MPI_Allreduce(MIN) of "I have a plan" and of the plan's
//            fingerprint (MIN and MAX): all ranks must hold the same plan
//   send     rank r != 0: the share's size (tag 1), then its bytes in chunks of at
//            most 1 GiB (tag 2), blocking
//   receive  rank 0: MPI_Iprobe for any size message (a 1 ms sleep between polls:
//            a waiting rank 0 leaves the cores to the workers), then that rank's
//            chunks
// A failure before ready takes part in the same Allreduce with "no plan", then
// the messages are gathered to rank 0 (Gather of lengths, Gatherv of text).
// The C bindings only (Open MPI would pull in its deprecated C++ ones).
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <set>
#include <thread>

#include <fmt/format.h>

#include "kdar/error.h"
#include "scaleout/fault_report.h"
#include "scaleout/mpi_session.h"

namespace kdar::scaleout {

namespace {

constexpr int kTagSize = 1, kTagData = 2;
constexpr uint64_t kChunk = uint64_t(1) << 30;

class PeerFailure final : public Error {
public:
    using Error::Error;
};

// "0–3, 7, 9–12" (ids ascending), cut after `maxChars`.
std::string idRanges(const std::vector<uint32_t>& ids, size_t maxChars = 160) {
    std::string out;
    for (size_t i = 0; i < ids.size();) {
        size_t j = i;
        while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) ++j;
        if (!out.empty()) out += ", ";
        if (out.size() > maxChars) return out + "…";
        out += j == i ? std::to_string(ids[i]) : fmt::format("{}–{}", ids[i], ids[j]);
        i = j + 1;
    }
    return out;
}

std::string shareText(const std::vector<uint32_t>& ids) {
    return fmt::format("{} subspace{}{}{}", ids.size(), ids.size() == 1 ? "" : "s", ids.empty() ? "" : ": ",
                       idRanges(ids));
}

enum class Phase { Setup, Running, Done };

class MpiExchange final : public SubspaceExchange {
public:
    MpiExchange(int rank, int size) : rank_(rank), size_(size) {}
    int workers() const override { return size_; }
    int self() const override { return rank_; }
    std::string workerName(int w) const override { return fmt::format("rank {}", w); }

    void ready(const std::vector<std::vector<uint32_t>>& shares, uint64_t fingerprint) override {
        if (phase_ != Phase::Setup) throw Error("one distributed render per mpirun");
        if (!agree(true, "")) {
            phase_ = Phase::Done;
            throw PeerFailure("another rank failed");
        }
        uint64_t lo = fingerprint, hi = fingerprint;
        MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_UINT64_T, MPI_MIN, MPI_COMM_WORLD);
        MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD);
        if (lo != hi) {
            phase_ = Phase::Done;
            if (rank_ != 0) throw PeerFailure("plans differ");
            throw Error(fmt::format("the ranks computed different plans (stage-1 fingerprints {:016x} and {:016x}): "
                                    "every rank must run the same kdar build on the same scene with the same "
                                    "options, and the same tracer (a CPU rank beside a Vulkan one needs "
                                    "--tracer shared)",
                                    lo, hi));
        }
        shares_ = shares;
        phase_ = Phase::Running;
        if (rank_ == 0) {
            for (int r = 1; r < size_; ++r) missing_.insert(r);
            armFaultReport(stopMessage());
        }
        injectFault();
    }

    void send(const std::vector<uint8_t>& share) override {
        uint64_t n = share.size();
        MPI_Send(&n, 1, MPI_UINT64_T, 0, kTagSize, MPI_COMM_WORLD);
        for (uint64_t off = 0; off < n; off += kChunk)
            MPI_Send(share.data() + off, int(std::min(kChunk, n - off)), MPI_BYTE, 0, kTagData, MPI_COMM_WORLD);
        phase_ = Phase::Done;
    }

    void receive(const std::function<void(int, std::vector<uint8_t>&&)>& onShare) override {
        ownDone_ = true;  // rank 0 receives once its own waves are done
        updateFaultReport(stopMessage());
        while (!missing_.empty()) {
            int flag = 0;
            MPI_Status st;
            MPI_Iprobe(MPI_ANY_SOURCE, kTagSize, MPI_COMM_WORLD, &flag, &st);
            if (!flag) {
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
                continue;
            }
            const int src = st.MPI_SOURCE;
            uint64_t n = 0;
            MPI_Recv(&n, 1, MPI_UINT64_T, src, kTagSize, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            std::vector<uint8_t> bytes(n);
            for (uint64_t off = 0; off < n; off += kChunk)
                MPI_Recv(bytes.data() + off, int(std::min(kChunk, n - off)), MPI_BYTE, src, kTagData, MPI_COMM_WORLD,
                         MPI_STATUS_IGNORE);
            received_ += n;
            onShare(src, std::move(bytes));
            missing_.erase(src);
            done_.push_back(src);
            updateFaultReport(stopMessage());
        }
        disarmFaultReport();
        phase_ = Phase::Done;
    }

    std::uint64_t bytesReceived() const override { return received_; }
    void setDevice(const std::string& name) override { device_ = name; }

    // Returns true when every rank has a plan; otherwise the failures'
    // messages are printed by rank 0 (each distinct one once, with its ranks).
    bool agree(bool ok, const std::string& message) {
        int all = ok ? 1 : 0;
        MPI_Allreduce(MPI_IN_PLACE, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
        if (all) return true;
        int len = ok ? 0 : int(std::min<size_t>(message.size(), 1 << 16));
        std::vector<int> lens(size_t(rank_ == 0 ? size_ : 0)), offs;
        MPI_Gather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
        std::string text;
        int total = 0;
        if (rank_ == 0)
            for (int l : lens) offs.push_back(total), total += l;
        text.resize(size_t(total));
        MPI_Gatherv(message.data(), len, MPI_CHAR, text.data(), lens.data(), offs.data(), MPI_CHAR, 0,
                    MPI_COMM_WORLD);
        if (rank_ == 0) {
            std::map<std::string, std::vector<uint32_t>> byMessage;
            for (int r = 0; r < size_; ++r)
                if (lens[size_t(r)] > 0) byMessage[text.substr(size_t(offs[size_t(r)]), size_t(lens[size_t(r)]))].push_back(uint32_t(r));
            for (const auto& [m, ranks] : byMessage) {
                const std::string who = int(ranks.size()) == size_ ? std::string()
                                        : fmt::format("rank{} {}: ", ranks.size() == 1 ? "" : "s", idRanges(ranks));
                fmt::print(stderr, "kdar: error: {}{}\n", who, abbreviated(m));
            }
        }
        return false;
    }

    Phase phase() const { return phase_; }

    // This rank's failure while the ranks run their shares: one line naming it.
    std::string runningFailure(const std::string& message) const {
        return fmt::format("kdar: error: rank {} of {} (device {}, {}): {}\n", rank_, size_,
                           device_.empty() ? "?" : device_, shareText(shares_[size_t(rank_)]), abbreviated(message));
    }

private:
    std::string stopMessage() const {
        std::string got, lost;
        const auto add = [this](std::string& to, int r) {
            to += fmt::format("{}rank {} ({})", to.empty() ? "" : "; ", r, shareText(shares_[size_t(r)]));
        };
        add(ownDone_ ? got : lost, 0);
        for (int r : done_) add(got, r);
        for (int r : missing_) add(lost, r);
        if (got.empty()) got = "none";
        return fmt::format(
            "kdar: error: the render was stopped before rank 0 had every share (mpirun ends all ranks when one dies "
            "or aborts: its message names that rank); no output was written. Shares complete at rank 0: {}. Not "
            "complete: {}.\n",
            got, lost);
    }

    // KDAR_FAULT_INJECT=kill:R or error:R (tests, docs/scale-out.md): rank R dies
    // (SIGKILL) or fails as a lost device would, once the shares are known.
    void injectFault() const {
        const char* v = std::getenv("KDAR_FAULT_INJECT");
        if (!v) return;
        const std::string s(v);
        const auto colon = s.find(':');
        if (colon == std::string::npos || std::atoi(s.c_str() + colon + 1) != rank_) return;
        if (s.compare(0, colon, "kill") == 0) ::raise(SIGKILL);
        if (s.compare(0, colon, "error") == 0)
            throw Error("device lost (injected by KDAR_FAULT_INJECT=" + s + ")");
    }

    int rank_, size_;
    Phase phase_ = Phase::Setup;
    std::vector<std::vector<uint32_t>> shares_;
    std::set<int> missing_;
    std::vector<int> done_;
    uint64_t received_ = 0;
    bool ownDone_ = false;
    std::string device_;
};

}  // namespace

bool builtWithMpi() { return true; }

MpiSession::MpiSession(int* argc, char*** argv) {
    setCurrentSession(this);
    const Launch l = launchFromEnvironment();
    if (l.size <= 1) return;
    int provided = 0;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    localSize_ = l.localSize;
}

MpiSession::~MpiSession() {
    setCurrentSession(nullptr);
    if (size_ > 1) MPI_Finalize();
}

SubspaceExchange& MpiSession::exchange() {
    if (!exchange_) exchange_ = std::make_unique<MpiExchange>(rank_, size_);
    return *exchange_;
}

int MpiSession::fail(const std::string& message) {
    auto& ex = static_cast<MpiExchange&>(exchange());
    switch (ex.phase()) {
        case Phase::Setup: ex.agree(false, message); return 1;
        case Phase::Running: {
            disarmFaultReport();  // rank 0's own failure: its line says it all
            const std::string line = ex.runningFailure(message);
            fmt::print(stderr, "{}", line);
            std::fflush(stderr);
            MPI_Abort(MPI_COMM_WORLD, 1);
            return 1;
        }
        case Phase::Done:
            if (rank_ == 0) fmt::print(stderr, "kdar: error: {}\n", abbreviated(message));
            return 1;
    }
    return 1;
}

bool MpiSession::isPeerFailure(const std::exception& e) { return dynamic_cast<const PeerFailure*>(&e) != nullptr; }

}  // namespace kdar::scaleout
