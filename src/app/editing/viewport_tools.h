#pragma once
// The tools on the viewport: one active tool per page (V select/move, R rectangle, B brush,
// E erase, P pen, Q lasso, M line, H hand, and each further binding of a mode under its own key), the overlay that draws the document's items, the selection,
// the handles and the gesture in progress over the GL image, and the status line's hint.
//
// Tools work in image coordinates at any zoom (the viewport's widgetToImage); lines and handles
// are drawn at a constant screen size, anti-aliased. A gesture in progress lives here only and
// never touches the document: it becomes one undo step when it ends (release, Enter,
// double-click), and Esc drops it. What a creating tool makes is the mode's business: the
// EditorSpec binds each tool to an item kind (edit_model.h); a tool with no binding is not
// offered.
#include <QElapsedTimer>
#include <QObject>
#include <QPointF>
#include <QRectF>

#include <map>
#include <optional>
#include <string>

#include "app/editing/edit_model.h"

class QKeyEvent;
class QMouseEvent;
class QPainter;
class QTransform;

namespace tl::app {
class Viewport;
}

namespace tl::app::editing {

class EditSession;

class ViewportTools : public QObject {
    Q_OBJECT
public:
    ViewportTools(Viewport* viewport, EditSession* session, QObject* parent = nullptr);
    ~ViewportTools() override;

    /// The active tool's gesture.
    ToolId tool() const { return m_tool; }
    EditSession* session() const { return m_session; }
    /// The gestures this page offers: select and hand always, the creating ones the spec binds.
    QList<ToolId> availableTools() const;
    /// Pick a gesture's tool (its first binding).
    bool setTool(ToolId t);
    /// The tools in tool-bar order: select, every binding of the spec, hand.
    struct ToolEntry {
        ToolId tool;
        int binding = -1;  // index into EditorSpec::tools; −1: select or hand
        QString name;      // "select", "brush", "vector"...
        QString title;
        QChar key;
    };
    QList<ToolEntry> toolEntries() const;
    bool setToolNamed(const QString& name);
    QString toolNamed() const;
    /// The active tool's binding (null for select and hand).
    const ToolBinding* activeBinding() const;
    /// Whether a mode's overlay layer (EditorSpec::overlays) is drawn; each starts as it says.
    bool overlayShown(const QString& id) const;
    void setOverlayShown(const QString& id, bool on);
    double overlayOpacity(const QString& id) const;
    void setOverlayOpacity(const QString& id, double opacity);
    /// The active tool's option values ({key: value}, each from its binding's default until set).
    nlohmann::json options() const;
    void setOption(const std::string& key, const nlohmann::json& value);
    /// The brush's width in image pixels ([ and ] change it by a quarter).
    double brushWidth() const { return m_brushWidth; }
    void setBrushWidth(double px);
    /// The one-line hint of the active tool ("Drag to draw a scribble · [ ] size · Esc cancels").
    QString hint() const;
    bool gestureInProgress() const { return m_mode != Mode::Idle; }
    /// Drop the gesture in progress; the document is untouched.
    void cancelGesture();
    /// The item the gesture in progress would make, for a live binding (ToolBinding::live) of a
    /// top-level list: its kind and JSON; nullopt otherwise. liveItemChanged() says it moved.
    struct LiveItem {
        QString kind;
        nlohmann::json item;
    };
    std::optional<LiveItem> liveItem() const;
    /// The edit the gesture in progress would make, for a live binding with an `edit`
    /// (ToolBinding::live); nullopt otherwise or while the edit is refused.
    std::optional<DocumentEdit> liveEdit() const;

    /// A key for the tools (tool keys, Esc, Enter, Backspace, Delete, arrows, [ ], Ctrl+A/D);
    /// true when it was used.
    bool handleKey(QKeyEvent* e);

    /// What the last paint drew, in widget coordinates, for tests that read the overlay back:
    /// every handle (a control point of a selected item) and every item's outline.
    struct DrawnHandle {
        ItemRef item;
        int point;
        QPointF at;
    };
    const std::vector<DrawnHandle>& drawnHandles() const { return m_drawnHandles; }
    /// The frame V shows around a single selected shape whose kind keeps transforms
    /// (ItemKind::transform), in widget coordinates: corners scale, `rotateHandle` rotates.
    struct TransformFrame {
        ItemRef item;
        QRectF box;
        QPointF centre;
        QPointF rotateHandle;
    };
    std::optional<TransformFrame> transformFrame() const;
    /// Points moved, scaled and rotated about their centroid.
    static std::vector<QPointF> transformed(std::vector<QPointF> points, const ShapeTransform& t);
    /// The probe's last reading (ToolId::Probe), its image point and the box it was drawn in.
    const std::optional<ProbeReading>& probeReading() const { return m_probe; }
    std::optional<QPointF> probePoint() const { return m_probePoint; }
    QRectF probeBox() const { return m_probeBox; }
    /// Read the probe at an image point (as a click there does); clearProbe hides it.
    void probeAt(QPointF imagePoint);
    void clearProbe();

signals:
    void toolChanged(ToolId tool);
    void optionsChanged();
    void hintChanged(const QString& hint);
    /// The live item appeared, grew or went (the gesture ended or was cancelled).
    void liveItemChanged();
    void probeChanged();

protected:
    bool eventFilter(QObject* watched, QEvent* event) override;

private:
    enum class Mode { Idle, Drawing, Pen, MovingItems, MovingPoint, RubberBand, Probing, Transforming };

    void press(QMouseEvent* e);
    void move(QMouseEvent* e);
    void release(QMouseEvent* e);
    void doubleClick(QMouseEvent* e);
    void paint(QPainter& p, const QTransform& imageToWidget);
    /// The items, the selection's handles and the gesture drawn through one slot's transform;
    /// `record` keeps the handles drawn for drawnHandles().
    void paintOver(QPainter& p, const QTransform& imageToWidget, bool record);
    void paintProbe(QPainter& p, QPointF widgetPoint);
    /// A widget point over the render (side by side) moved to the same image point over the input.
    QPointF overA(QPointF widgetPoint) const;

    QPointF toImage(QPointF widgetPoint) const;
    /// The topmost visible, unlocked item under a widget point.
    std::optional<ItemRef> itemAt(QPointF widgetPoint) const;
    /// A handle (control point) of a selected item under a widget point.
    std::optional<std::pair<ItemRef, int>> handleAt(QPointF widgetPoint) const;
    /// The control points a user can drag: a rectangle's four corners, else the points.
    std::vector<QPointF> handlesOf(const Geometry& g) const;
    Geometry withHandleMoved(const Geometry& g, int handle, QPointF to) const;
    /// The geometry an item is drawn with now: the document's, or the drag's preview.
    Geometry shownGeometry(const ItemRef& r) const;
    void finishCreating();
    /// The gesture in progress as the kinds' create() gets it (the pen's curve flattened).
    Gesture gesture() const;
    /// The item a binding's kind makes of a gesture, with the binding's template merged in.
    nlohmann::json itemOf(const ToolBinding& b, const ItemKind& k, const Gesture& g) const;
    void commitMove();
    void nudge(QPointF delta);
    void insertPointAt(const ItemRef& r, QPointF imagePoint);
    void deleteSelection();
    void updateCursor();
    /// Step a "choice" option of the binding to its next value (the binding's cycle key).
    void stepChoice(const ToolBinding& b, const std::string& key);
    void changed();

    Viewport* m_viewport;
    EditSession* m_session;
    int m_overlayId = 0;
    ToolId m_tool = ToolId::Select;
    int m_binding = -1;  // the active binding (EditorSpec::tools), −1 for select and hand
    // A binding taken for one drag by its modifiers (ToolBinding::dragModifiers): the tool and
    // binding to return to when the gesture ends.
    std::optional<std::pair<ToolId, int>> m_borrowedFrom;
    void returnBorrowedTool();
    double m_brushWidth = 12.0;
    Mode m_mode = Mode::Idle;
    // The gesture in progress.
    std::vector<QPointF> m_points;        // image points drawn so far
    std::vector<double> m_times;          // brush: seconds from the press to each point
    QElapsedTimer m_gestureClock;
    std::map<int, nlohmann::json> m_options;  // per binding: the values the user set
    QHash<QString, bool> m_overlayShown;      // set by the user; else the layer's default
    QHash<QString, double> m_overlayOpacity;
    std::vector<int> m_curved;            // pen: points placed with a drag
    bool m_polygonByClicks = false;       // lasso with Alt: click by click
    QPointF m_pressWidget, m_pressImage, m_lastImage;
    bool m_dragged = false;
    QPointF m_moveDelta;                  // moving items: image offset so far
    ItemRef m_pointItem;                  // moving a point: which item and handle
    int m_pointIndex = -1;
    QPointF m_pointTo;
    bool m_keepAspect = false;            // moving a rectangle's corner with Shift
    QList<ItemRef> m_bandBase;            // rubber band: the selection it adds to
    std::optional<QPointF> m_hover;       // widget point under the cursor
    std::vector<DrawnHandle> m_drawnHandles;
    bool m_rotating = false;             // transforming: rotate (else scale)
    QPointF m_transformCentre;           // widget point the transform turns about
    ShapeTransform m_transform;
    std::optional<ProbeReading> m_probe;
    std::optional<QPointF> m_probePoint;
    QRectF m_probeBox;
};

}  // namespace tl::app::editing
