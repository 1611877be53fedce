#include "core/progress.h"

#include <unistd.h>

#include <csignal>
#include <cstdio>

namespace tl {

bool Progress::step(const std::string& stage, double done, double total) {
    show(stage, total > 0 ? done / total : 0.0);
    return !cancelled();
}

TerminalProgress::TerminalProgress(bool enabled) : m_enabled(enabled && isatty(STDERR_FILENO)) {}

TerminalProgress::~TerminalProgress() {
    if (m_drawn) std::fputc('\n', stderr);
}

void TerminalProgress::show(const std::string& stage, double fraction) {
    if (!m_enabled) return;
    std::lock_guard lock(m_mutex);
    auto now = std::chrono::steady_clock::now();
    bool finished = fraction >= 1.0;
    if (stage == m_lastStage && !finished && now - m_lastDraw < std::chrono::milliseconds(100)) return;
    if (m_drawn && stage != m_lastStage) std::fputc('\n', stderr);
    m_lastStage = stage;
    m_lastDraw = now;
    constexpr int kWidth = 40;
    int filled = static_cast<int>(fraction * kWidth + 0.5);
    filled = filled < 0 ? 0 : (filled > kWidth ? kWidth : filled);
    std::fprintf(stderr, "\r%-24.24s [%.*s%*s] %3d%%", stage.c_str(), filled,
                 "########################################", kWidth - filled, "",
                 static_cast<int>(fraction * 100 + 0.5));
    std::fflush(stderr);
    m_drawn = true;
}

namespace {
std::atomic<Progress*> g_guarded{nullptr};
std::atomic<int> g_signal{0};
void onInterrupt(int sig) {
    int none = 0;
    g_signal.compare_exchange_strong(none, sig);
    if (Progress* p = g_guarded.load()) p->cancel();
}
}  // namespace

InterruptGuard::InterruptGuard(Progress& progress) {
    g_signal.store(0);
    g_guarded.store(&progress);
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
}

InterruptGuard::~InterruptGuard() {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    g_guarded.store(nullptr);
}

bool InterruptGuard::interrupted() { return g_signal.load() != 0; }

int InterruptGuard::exitStatus() { return g_signal.load() == SIGTERM ? 128 + SIGTERM : 130; }

}  // namespace tl
