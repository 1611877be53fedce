#pragma once
// Frames for the viewer off the GUI thread: a reader thread with its own frame source decodes
// the frame asked for (the newest request wins: a scrub that moved on is not decoded for
// frames already passed), hands it back as a signal, then reads ahead in the playing direction
// into the frame cache, so a large movie scrubs and plays without freezing the window.
//
// Frames come linearized through core/cache (linearFrame: the process-wide FrameCache, shared
// with the renders), as float for the viewport.
#include <QObject>
#include <QString>

#include <condition_variable>
#include <mutex>
#include <thread>

#include "core/cache/frame_cache.h"
#include "core/color/transfer.h"

namespace tl::app {

class FrameReader : public QObject {
    Q_OBJECT
public:
    /// Frames read ahead of the one asked for, in the playing direction.
    static constexpr int kReadAhead = 8;

    FrameReader(QString path, ColorSpace colorSpace, int frameCount, QObject* parent = nullptr);
    ~FrameReader() override;  // stops the thread (a decode in flight finishes first)

    /// Ask for a frame; `direction` (+1 forward, −1 backward, 0 none) is where to read ahead.
    void request(int frame, int direction = 0);
    /// Frames decoded so far on the reader thread, and read ahead into the cache (for tests).
    int decodedCount() const;
    int readAheadCount() const;
    /// True when the last decode ran on a thread other than the caller's (the GUI's).
    bool decodesOffThread() const;

signals:
    void frameReady(int frame, FramePtr image);
    void failed(int frame, const QString& message);

private:
    void run();

    QString m_path;
    ColorSpace m_colorSpace;
    int m_frameCount;
    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    int m_requested = -1;      // the newest request not yet taken, or −1
    int m_direction = 0;
    bool m_stop = false;
    int m_decoded = 0;
    int m_readAhead = 0;
    std::thread::id m_decodeThread;
    std::thread m_thread;
};

}  // namespace tl::app
