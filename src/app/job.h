#pragma once
// Long work (preparing a capture, propagating masks, rendering) off the GUI thread. Jobs run one
// at a time on one long-lived worker thread, so a GPU context a render acquires stays current on
// the thread that made it. Progress comes back to the GUI thread as signals; cancel() asks the
// job's Progress to stop, and the engine then returns Error::cancelled() without leaving an output
// under its final name.
#include <QObject>
#include <QString>
#include <QThread>
#include <QWidget>

#include <functional>

#include "core/error.h"
#include "core/progress.h"

class QLabel;
class QProgressBar;
class QPushButton;

namespace tl::app {

class JobRunner : public QObject {
    Q_OBJECT
public:
    using Work = std::function<Status(Progress&)>;
    using Done = std::function<void(const Status&)>;

    explicit JobRunner(QObject* parent = nullptr);
    ~JobRunner() override;  // cancels a running job and waits for it

    /// Start `work` on the worker; `done` runs on the GUI thread with its result (also when it
    /// was cancelled). False when a job is already running.
    bool start(const QString& title, Work work, Done done = {});
    bool isRunning() const { return m_running; }
    QString title() const { return m_title; }
    void cancel();
    /// Block (processing events) until the running job finishes; false on timeout.
    bool wait(int timeoutMs);

signals:
    void started(const QString& title);
    void progressed(const QString& stage, double fraction);
    void finished(const QString& title, bool ok, bool cancelled, const QString& message);

private:
    class QueuedProgress;
    QThread m_thread;
    QObject* m_worker = nullptr;  // lives on m_thread
    bool m_running = false;
    QString m_title;
    QueuedProgress* m_progress = nullptr;
};

/// The status-bar strip of a JobRunner: title, progress bar, Cancel. Hidden while idle.
class JobBar : public QWidget {
    Q_OBJECT
public:
    explicit JobBar(JobRunner* runner, QWidget* parent = nullptr);
    QPushButton* cancelButton() const { return m_cancel; }

private:
    QLabel* m_label;
    QProgressBar* m_bar;
    QPushButton* m_cancel;
};

}  // namespace tl::app
