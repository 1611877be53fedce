#pragma once
// One open project on its mode's page: the skeleton every mode editor shares — a tool bar with the
// viewport tools, the central viewport, the outliner and the inspector on the right and, for
// clips, a timeline with the selected item's keyframe lanes (app/editing/). Slot A shows the
// project's input at the timeline's frame, slot B the render of the document (its still, or a
// clip's frame at the timeline: the mode's `render` to an EXR in the project's cache folder, on
// the worker thread, started at once after each edit, a stale one cancelled; a mode's proxy
// first where it has one, or its incremental update instead: ModeInfo::proxyScale,
// ::incrementalPreview), side by side, as an A/B toggle or as a split wipe.
//
// Preview renders go to <project folder>/.timelight-cache/preview/ (untitled projects: the user
// cache folder), one file per project, replaced atomically by each render.
#include <QTimer>
#include <QWidget>

#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "core/cache/frame_cache.h"
#include "core/io/frame_source.h"

class QAction;
class QComboBox;
class QDoubleSpinBox;
class QHBoxLayout;
class QLabel;
class QToolBar;
class QScrollArea;

namespace tl {
class IncrementalPreview;
struct LoadedDocument;
struct ModeInfo;
}  // namespace tl

namespace tl::app {

class FrameReader;
class JobRunner;
class Project;
class Timeline;
namespace editing {
class EditSession;
class Inspector;
class KeyframeLanes;
class TimelineStrips;
struct ItemRef;
class Outliner;
class ViewportTools;
struct EditorSpec;
struct OutputTimeline;
class FrameRenderer;
struct StopsField;
}  // namespace editing
class Viewport;
struct StudioMode;

class ProjectView : public QWidget {
    Q_OBJECT
public:
    ProjectView(std::unique_ptr<Project> project, const StudioMode& page, JobRunner* jobs, QWidget* parent = nullptr);
    ~ProjectView() override;

    Project* project() const { return m_project.get(); }
    Viewport* viewport() const { return m_viewport; }
    Timeline* timeline() const { return m_timeline; }
    editing::Inspector* inspector() const { return m_inspector; }
    editing::EditSession* session() const { return m_session; }
    editing::ViewportTools* tools() const { return m_tools; }
    editing::Outliner* outliner() const { return m_outliner; }
    editing::KeyframeLanes* lanes() const { return m_lanes; }
    editing::TimelineStrips* strips() const { return m_strips; }
    /// A page window (EditorSpec::pageWindows) by its id, once it has been shown (else null).
    QWidget* pageWindow(const QString& id) const {
        auto it = m_pageWindows.find("window-" + id);
        return it == m_pageWindows.end() ? nullptr : it->second;
    }
    /// Run a mode's item action that works on the worker (ItemAction::job) for an item.
    void runItemJob(const QString& actionId, const editing::ItemRef& item);
    /// Preview renders cancelled because a newer edit came (a test hook).
    int cancelledPreviews() const { return m_cancelledPreviews; }
    /// Preview renders finished and shown (full size or incremental; proxies count apart).
    int shownPreviews() const { return m_shownPreviews; }
    /// Proxy previews shown (a mode's reduced size, before the full size replaces it).
    int proxyPreviews() const { return m_proxyPreviews; }
    /// What B shows: "proxy", "full", or "incremental: " and what the update did (a test hook).
    QString lastPreview() const { return m_lastPreview; }
    /// Frames B skipped since playback started, because it renders slower than the clip plays.
    int droppedPreviewFrames() const { return m_droppedPreviewFrames; }
    /// The input's frame source (null when it failed to open; inputError() says why).
    FrameSource* source() const { return m_source.get(); }
    QString inputError() const { return m_inputError; }
    /// The frame of the input shown in slot A (clips arrive from the reader thread: a moment
    /// after the timeline moved).
    int shownFrame() const { return m_shownFrame; }
    FrameReader* reader() const { return m_reader.get(); }

    /// A page whose timeline shows the document's output frames (EditorSpec::outputTimeline):
    /// whether it does now, or the input's frames (the toolbar's "Output frames").
    bool timelineShowsOutput() const { return m_timelineShowsOutput; }
    void setTimelineShowsOutput(bool on);

    /// True when the document's mode has a render engine in this build.
    bool canRender() const;
    /// True when the document renders one still (its mode says so: ModeInfo::stillOutput).
    bool rendersStill() const;
    /// Render the document's still into the preview slot (B) on the worker; false when the worker
    /// is busy (the request is kept and runs when it frees) or the mode has no engine.
    bool renderPreview();
    bool previewPending() const { return m_previewPending; }
    /// True when B shows the render of the document as it is now (nothing scheduled or running).
    bool previewUpToDate() const { return !m_previewPending && !m_previewQueued && !m_renderSoon.isActive(); }
    /// Render to a file on the worker, with the progress bar and Cancel; `done` gets the status.
    bool renderTo(const QString& output, std::function<void(const Status&)> done = {});
    /// What the preview renders: the document without its hidden items, with the item a live
    /// tool is drawing or the edit its gesture would make (ToolBinding::live).
    nlohmann::json previewRoot() const;

signals:
    void titleChanged();
    /// An error for the user (the engine's message), for a dialog.
    void errorRaised(const QString& message);


protected:
    /// The viewer's and the transport's plain keys, wherever the focus is in this project but in
    /// a field that takes them itself.
    void keyPressEvent(QKeyEvent* e) override;

private:
    /// The timeline shows the output clip the mode's spec names (EditorSpec::outputClip), else the input.
    void fitTimelineToOutput();
    /// The spec's output timeline, if the page has one.
    const editing::OutputTimeline* outputTimeline() const;
    /// The session's map between the timeline's frames and the items' time (see OutputTimeline).
    void setTimeMap(int timelineFrames);
    void buildToolBar();
    /// A document multiplier in stops on the tool bar (EditorSpec::stopsFields).
    void addStopsField(QHBoxLayout* row, const editing::StopsField& f);
    void openInput();
    void showFrame(int timelineFrame);
    void documentChanged(const QString& pointer);
    /// Render the preview on the next event-loop turn, a proxy first when the mode has one.
    void schedulePreview();
    /// A preview job ended: false when it succeeded; else B says why (a cancel says nothing).
    bool previewFailed(const Status& s);
    /// The timeline's frame through the page's FrameRenderer (EditorSpec::frameRenderer).
    bool renderWithFrameRenderer(const editing::EditorSpec& spec, const LoadedDocument& doc, int frame, const std::string& gpu);
    std::shared_ptr<editing::FrameRenderer> m_frameRenderer;
    bool m_quickPreview = false;    // the tool bar's quick-preview toggle
    std::map<QString, QWidget*> m_pageWindows;  // EditorSpec::pageWindows, by action name, once shown
    bool m_lastFrameQuick = false;  // the frame B shows (or renders) is the quick one
    /// The mode's incremental preview (ModeInfo::incrementalPreview) updated on the worker.
    bool updateIncrementally(const ModeInfo& mode, const LoadedDocument& doc, const std::string& gpu);
    QString previewPath() const;
    /// True when B shows the output frame at the timeline's frame (a clip page whose document
    /// renders clips), false when it shows the document's still.
    bool previewsTimelineFrame() const;

    std::unique_ptr<Project> m_project;
    const StudioMode& m_page;
    JobRunner* m_jobs;
    QToolBar* m_toolBar;
    QWidget* m_toolOptionsRow;
    Viewport* m_viewport;
    Timeline* m_timeline;
    editing::EditSession* m_session = nullptr;
    editing::ViewportTools* m_tools;
    editing::Outliner* m_outliner = nullptr;
    /// The timeline's clip: the input's frames and rate, or the output's own (an animation).
    std::pair<int, double> m_inputClip{1, 0.0}, m_timelineClip{1, 0.0};
    bool m_timelineShowsOutput = true;  // a page with an output timeline (EditorSpec::outputTimeline)
    editing::Inspector* m_inspector;
    editing::KeyframeLanes* m_lanes;
    editing::TimelineStrips* m_strips = nullptr;
    QScrollArea* m_inspectorScroll;
    QLabel* m_hint;
    nlohmann::json m_lastPreviewRoot;
    int m_cancelledPreviews = 0;
    int m_shownPreviews = 0;
    int m_proxyPreviews = 0;
    QString m_lastPreview;
    bool m_fullSizeNext = false;  // the proxy of this state is shown: the full size is next
    std::shared_ptr<IncrementalPreview> m_incremental;
    bool m_updatingIncrementally = false;  // the preview job running is an incremental update
    int m_droppedPreviewFrames = 0;  // B frames skipped since playback started
    QLabel* m_info;
    QLabel* m_readout;
    QComboBox* m_compare;
    QDoubleSpinBox* m_exposure;
    QDoubleSpinBox* m_gamma;
    QTimer m_renderSoon;  // zero delay: the preview starts on the next event-loop turn
    std::unique_ptr<FrameSource> m_source;
    std::unique_ptr<FrameReader> m_reader;
    QString m_inputError;
    int m_shownFrame = -1;
    bool m_previewPending = false;
    bool m_previewQueued = false;
    bool m_stillPreview = false;
};

}  // namespace tl::app
