#include "app/frame_reader.h"

#include <QMetaObject>

#include "core/io/frame_source.h"

namespace tl::app {

FrameReader::FrameReader(QString path, ColorSpace colorSpace, int frameCount, QObject* parent)
    : QObject(parent), m_path(std::move(path)), m_colorSpace(colorSpace), m_frameCount(frameCount) {
    m_thread = std::thread([this] { run(); });
}

FrameReader::~FrameReader() {
    {
        std::lock_guard lock(m_mutex);
        m_stop = true;
    }
    m_wake.notify_all();
    m_thread.join();
}

void FrameReader::request(int frame, int direction) {
    {
        std::lock_guard lock(m_mutex);
        m_requested = frame;
        m_direction = direction > 0 ? 1 : direction < 0 ? -1 : 0;
    }
    m_wake.notify_all();
}

int FrameReader::decodedCount() const {
    std::lock_guard lock(m_mutex);
    return m_decoded;
}

int FrameReader::readAheadCount() const {
    std::lock_guard lock(m_mutex);
    return m_readAhead;
}

bool FrameReader::decodesOffThread() const {
    std::lock_guard lock(m_mutex);
    return m_decodeThread != std::thread::id() && m_decodeThread != std::this_thread::get_id();
}

void FrameReader::run() {
    // The source lives on this thread alone: decoders are not required to be thread-safe.
    std::unique_ptr<FrameSource> source;
    QString openError;
    if (auto s = openFrameSource(m_path.toStdString())) source = std::move(*s);
    else openError = QString::fromStdString(s.error().message);
    while (true) {
        int frame = -1, direction = 0;
        {
            std::unique_lock lock(m_mutex);
            m_wake.wait(lock, [&] { return m_stop || m_requested >= 0; });
            if (m_stop) return;
            frame = m_requested;
            direction = m_direction;
            m_requested = -1;
        }
        if (!source) {
            QMetaObject::invokeMethod(this, [this, frame, openError] { emit failed(frame, openError); }, Qt::QueuedConnection);
            continue;
        }
        auto f = linearFrame(*source, frame, m_colorSpace, PixelType::Float);
        {
            std::lock_guard lock(m_mutex);
            ++m_decoded;
            m_decodeThread = std::this_thread::get_id();
        }
        if (f) {
            FramePtr image = *f;
            QMetaObject::invokeMethod(this, [this, frame, image] { emit frameReady(frame, image); }, Qt::QueuedConnection);
        } else {
            const QString message = QString::fromStdString(f.error().message);
            QMetaObject::invokeMethod(this, [this, frame, message] { emit failed(frame, message); }, Qt::QueuedConnection);
        }
        // Read ahead where playback goes next, until a new request comes.
        for (int k = 1; direction != 0 && k <= kReadAhead; ++k) {
            const int next = frame + direction * k;
            if (next < 0 || next >= m_frameCount) break;
            {
                std::lock_guard lock(m_mutex);
                if (m_stop || m_requested >= 0) break;
            }
            if (!linearFrame(*source, next, m_colorSpace, PixelType::Float)) break;
            std::lock_guard lock(m_mutex);
            ++m_readAhead;
        }
    }
}

}  // namespace tl::app
