#include "app/job.h"

#include <QCoreApplication>
#include <QElapsedTimer>
#include <QHBoxLayout>
#include <QLabel>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>

#include <memory>

namespace tl::app {

/// A Progress whose reports are posted to the GUI thread (at most about 30 a second).
class JobRunner::QueuedProgress : public Progress {
public:
    explicit QueuedProgress(JobRunner* runner) : m_runner(runner) { m_clock.start(); }

protected:
    void show(const std::string& stage, double fraction) override {
        if (fraction < 1.0 && m_clock.elapsed() < 33 && m_reported) return;
        m_reported = true;
        m_clock.restart();
        QPointer<JobRunner> r = m_runner;
        QString s = QString::fromStdString(stage);
        QMetaObject::invokeMethod(m_runner, [r, s, fraction] { if (r) emit r->progressed(s, fraction); },
                                  Qt::QueuedConnection);
    }

private:
    JobRunner* m_runner;
    QElapsedTimer m_clock;
    bool m_reported = false;
};

JobRunner::JobRunner(QObject* parent) : QObject(parent) {
    m_thread.setObjectName("timelight jobs");
    m_worker = new QObject;
    m_worker->moveToThread(&m_thread);
    connect(&m_thread, &QThread::finished, m_worker, &QObject::deleteLater);
    m_thread.start();
}

JobRunner::~JobRunner() {
    cancel();
    m_thread.quit();
    m_thread.wait();
}

bool JobRunner::start(const QString& title, Work work, Done done) {
    if (m_running) return false;
    m_running = true;
    m_title = title;
    auto progress = std::make_shared<QueuedProgress>(this);
    m_progress = progress.get();
    emit started(title);
    QPointer<JobRunner> self = this;
    QMetaObject::invokeMethod(m_worker, [self, work = std::move(work), done = std::move(done), progress, title] {
        Status status;
        try {
            status = work(*progress);
        } catch (const std::exception& e) {
            status = Error::internal(std::string("unexpected failure: ") + e.what());
        }
        QMetaObject::invokeMethod(
            QCoreApplication::instance(),
            [self, done, status, progress, title] {
                if (!self) return;
                self->m_running = false;
                self->m_progress = nullptr;
                const bool cancelled = !status.ok() && status.error().kind == ErrorKind::Cancelled;
                if (done) done(status);
                emit self->finished(title, status.ok(), cancelled,
                                    status.ok() ? QString() : QString::fromStdString(status.error().message));
            },
            Qt::QueuedConnection);
    }, Qt::QueuedConnection);
    return true;
}

void JobRunner::cancel() {
    if (m_progress) m_progress->cancel();
}

bool JobRunner::wait(int timeoutMs) {
    QElapsedTimer t;
    t.start();
    while (m_running && t.elapsed() < timeoutMs) QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    return !m_running;
}

JobBar::JobBar(JobRunner* runner, QWidget* parent) : QWidget(parent) {
    auto* layout = new QHBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    m_label = new QLabel;
    m_bar = new QProgressBar;
    m_bar->setRange(0, 1000);
    m_bar->setFixedWidth(220);
    m_bar->setTextVisible(false);
    m_cancel = new QPushButton("Cancel");
    m_cancel->setObjectName("jobCancel");
    layout->addWidget(m_label);
    layout->addWidget(m_bar);
    layout->addWidget(m_cancel);
    hide();
    connect(m_cancel, &QPushButton::clicked, runner, &JobRunner::cancel);
    connect(runner, &JobRunner::started, this, [this](const QString& title) {
        m_label->setText(title);
        m_bar->setValue(0);
        m_cancel->setEnabled(true);
        show();
    });
    connect(runner, &JobRunner::progressed, this, [this, runner](const QString& stage, double f) {
        m_label->setText(runner->title() + " — " + stage);
        m_bar->setValue(int(f * 1000));
    });
    connect(runner, &JobRunner::finished, this, [this] { hide(); });
}

}  // namespace tl::app
