#pragma once
// Progress and cancellation for long work. Every long operation takes a Progress& and calls
// step() as it goes; when step() returns false (the user pressed Ctrl+C or Cancel) the operation
// stops and returns Error::cancelled(), leaving no half-written output under its final name.
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace tl {

class Progress {
public:
    virtual ~Progress() = default;
    /// Report that `done` of `total` units of `stage` are finished. Returns false when the work
    /// should stop. Thread-safe.
    bool step(const std::string& stage, double done, double total);
    bool cancelled() const { return m_cancel.load(std::memory_order_relaxed); }
    void cancel() { m_cancel.store(true, std::memory_order_relaxed); }

protected:
    virtual void show(const std::string& /*stage*/, double /*fraction*/) {}

private:
    std::atomic<bool> m_cancel{false};
};

/// Progress that shows nothing (tests, --quiet); can still be cancelled.
class SilentProgress : public Progress {};

/// A progress bar on stderr, redrawn at most 10 times a second; shown only on a terminal.
class TerminalProgress : public Progress {
public:
    explicit TerminalProgress(bool enabled);
    ~TerminalProgress() override;

protected:
    void show(const std::string& stage, double fraction) override;

private:
    bool m_enabled;
    bool m_drawn = false;
    std::mutex m_mutex;
    std::string m_lastStage;
    std::chrono::steady_clock::time_point m_lastDraw{};
};

/// Route SIGINT (Ctrl+C) and SIGTERM (kill, a render farm stopping a job) to progress.cancel()
/// for the lifetime of this object: the work stops at its next step and removes its temporaries.
class InterruptGuard {
public:
    explicit InterruptGuard(Progress& progress);
    ~InterruptGuard();
    /// True when an interrupt arrived while the guard was alive.
    static bool interrupted();
    /// The exit status for the signal that arrived: 130 for SIGINT, 143 for SIGTERM (128 + signal
    /// number, as a shell reports a process the signal ended).
    static int exitStatus();
};

}  // namespace tl
