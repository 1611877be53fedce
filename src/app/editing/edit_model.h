#pragma once
// How a mode declares what its editor edits, for the generic toolkit (tools on the viewport, the
// outliner, the inspector, keyframe lanes). The toolkit names no mode: a mode's editor folder
// (app/editors/<mode>/) registers an EditorSpec for its document mode, and every page of that
// mode gets the tools, the outliner and the lanes. A mode with no spec still gets the view
// tools (select, hand) and the document's fields in the inspector.
//
// An item is one JSON value in the document: an element of a list (`"/scribbles"`, each a
// `{"points": [[x, y], ...], "width_px": 8}`) or a single value (`"/rect"`: `[x0, y0, x1, y1]`).
// Its kind says how to read its geometry at a frame (shape, width), how to write a moved or
// reshaped geometry back, how to make a new item out of a tool's gesture, and which of its
// properties are keyframed. Geometry is in image pixels of the page's input (x right, y down).
//
// The ready-made kinds below cover the documents' usual layouts (point lists, point objects,
// rectangles, keyed shapes); a mode may build its own ItemKind with other functions.
#include <QColor>
#include <QHash>
#include <QPointF>
#include <QString>

class QPainter;
class QTransform;
class QWidget;

#include <nlohmann/json.hpp>

#include "core/document/document.h"
#include "core/document/mode_registry.h"
#include "core/image/image.h"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace tl::app::editing {

class EditSession;

/// The viewport tools of the toolkit (the gestures); each mode binds the creating ones to its
/// item kinds. Line: a drag from one point to another (an arrow: a motion, a direction).
/// Probe: a click reads what the mode computes at a pixel (EditorSpec::probe), changing nothing.
enum class ToolId { Select, Rectangle, Brush, Erase, Pen, Lasso, Hand, Line, Probe };

/// "select", "rectangle", ..., the key that picks the tool (V R B E P Q H M) and its title.
const char* toolName(ToolId t);
QChar toolKey(ToolId t);
QString toolTitle(ToolId t);

enum class Shape { Rect, Polyline, Polygon, Point };

/// What an item looks like at a frame: its points (a rectangle: two corners, x0 y0 then x1 y1),
/// the brush width of a stroke (0: a hairline), and whether the outline closes.
struct Geometry {
    Shape shape = Shape::Polyline;
    std::vector<QPointF> points;
    double width = 0.0;
    bool arrow = false;  // a polyline drawn with an arrowhead at its last point (a motion)
    /// Drawn as the Catmull-Rom curve through the points (core/geometry/spline.h,
    /// sampleCatmullRom), as an engine reads a curved path; the points stay the handles.
    bool curve = false;
    bool operator==(const Geometry&) const = default;
};

/// What a finished gesture of a creating tool drew, in image pixels.
struct Gesture {
    ToolId tool = ToolId::Brush;
    /// The path: a rectangle's two dragged corners; a brush's or lasso's points; the pen's
    /// clicked points, the spans beside a curved point flattened along the Catmull-Rom curve
    /// through them (core/geometry/spline.h, sampleCatmullRomAt), so every kind gets the shape drawn.
    std::vector<QPointF> points;
    double width = 0.0;                  // brush and erase
    std::vector<QPointF> controlPoints;  // pen: the clicked points themselves
    std::vector<int> curved;             // pen: indices into controlPoints placed with a drag
    /// Brush: seconds from the press to each point of `points` (the drawing speed).
    std::vector<double> times;
    /// The tool's options as the user set them (ToolBinding::options: {key: value}).
    nlohmann::json options = nlohmann::json::object();
    /// For a binding of a nested kind: the parent item the new item would go into (the selected
    /// one, EditSession::activeParent); of a top-level kind: the selected item of that kind; −1
    /// when none is. And the page's time (the items' time).
    int parent = -1;
    double time = 0.0;
};

/// One item of a document: which kind, its index in the kind's list (0 for a single item) and,
/// for a kind nested in another's items, the index of the item it belongs to.
struct ItemRef {
    QString kind;
    int index = 0;
    int parent = -1;
    bool operator==(const ItemRef&) const = default;
    auto operator<=>(const ItemRef&) const = default;
};
inline size_t qHash(const ItemRef& r, size_t seed = 0) { return qHashMulti(seed, r.kind, r.index, r.parent); }

/// What a tool's gesture does to a document when it is not adding an item (ToolBinding::edit):
/// the value at each pointer becomes its value (null: removed), all as one undo step named
/// `text`; `select` is selected afterwards when given.
struct DocumentEdit {
    std::vector<std::pair<std::string, nlohmann::json>> values;
    QString text;
    std::optional<ItemRef> select;
    /// An item action whose job runs once the edit is applied (a retime correction fed back
    /// re-tracks its object from the corrected frame on): ItemAction::id and its item.
    std::optional<std::pair<QString, ItemRef>> thenRun;
};

/// A keyframed property of an item: its keys are the objects of `keysKey`, each with a time under
/// `timeKey` and an interpolation under `interpKey`. Setting a key (K) writes the item's geometry
/// as it is shown at the frame back at that frame (ItemKind::setGeometry makes the key).
struct KeyedProperty {
    QString title;                     // "Shape"
    std::string keysKey = "keys";      // the item's list of keys
    std::string timeKey = "t";
    std::string interpKey = "interp";  // "" when the keys have no interpolation field
};

/// A move, scale or rotation of an item's shape about the centroid of its points (degrees
/// clockwise, image y down), as V drags it: the item, its frame's corner handles, the handle above.
struct ShapeTransform {
    QPointF translate;
    double scale = 1.0;
    double rotationDeg = 0.0;
};

struct ItemKind {
    QString id;                        // "scribble"
    QString title;                     // "Scribbles", the outliner's group
    std::string pointer;               // "/scribbles": a list of items, or a single item
    bool single = false;               // true: `pointer` is one item (absent: none yet)
    bool ordered = true;               // list order matters (the outliner offers reordering)
    std::string nameKey;               // field holding the item's name ("id"); "" → "Scribble 3"
    /// A list of the items' names kept in step with the list (motion blur's back-to-front
    /// `order`): a reorder writes the names in the new order there; when the document has one,
    /// names removed from the list leave it and new ones are appended. "" for none.
    std::string orderPointer;
    /// The item's list of point objects ({x, y, colour...}), whose fields the inspector shows for
    /// a selected control point; "" when its points are bare [x, y].
    std::string pointObjectsKey;
    std::optional<KeyedProperty> keyed;
    std::function<Geometry(const nlohmann::json& item, double frame)> geometry;
    /// Write a moved or reshaped geometry back (at `frame`: a keyed item sets that key).
    std::function<void(nlohmann::json& item, const Geometry& g, double frame)> setGeometry;
    /// A new item from a gesture of a tool bound to this kind (the binding's template merged in).
    std::function<nlohmann::json(const Gesture& g, double frame)> create;
    std::function<QColor(const nlohmann::json& item)> colour;
    /// The colour from the whole document, for a nested kind drawn in its parent's colour (a
    /// shutter's annotations); takes precedence over `colour`.
    std::function<QColor(const nlohmann::json& root, const ItemRef& item)> colourIn;
    /// Write a transform of the item at `frame` as the kind keeps one (a keyed annotation's
    /// position, scale and rotation in that frame's key; the identity keys the item as it is, K).
    /// Set: V offers scale and rotate handles for it, and moves go through it. Unset: moves
    /// rewrite the points through setGeometry, and no scale or rotate handles.
    std::function<void(nlohmann::json& item, const ShapeTransform& t, double frame)> transform;
    /// What Duplicate makes of an item (its copy with a free name given): unset, the copy; a
    /// retime object makes a `source` duplicate that shares the original's masks.
    std::function<nlohmann::json(const nlohmann::json& original, const nlohmann::json& copy)> duplicate;
};

/// A creating tool bound to a kind on this mode's page, with the status bar's hint.
struct ToolBinding {
    ToolId tool;
    QString kind;                      // ItemKind::id
    nlohmann::json itemTemplate = nlohmann::json::object();  // merged into every new item
    QString hint;                      // "Drag to draw a scribble"
    /// The page previews the item while it is drawn, at every mouse move (a light stroke growing
    /// under the brush), not only when the gesture ends; the document still changes only then.
    /// With `edit`, the preview shows the edit the gesture would make (a drag in time).
    bool live = false;
    /// Options the tool bar offers while this tool is active, handed to create() in
    /// Gesture::options: [{"key", "label", "kind": "number" | "bool" | "color", "default",
    /// "min", "max", "step", "description"}] (a colour is linear [r, g, b]).
    nlohmann::json options = nlohmann::json::array();
    // A page may bind one gesture more than once (R: GrabCut's rectangle, G: an HDR region);
    // each binding is then a tool of its own, with its key, name and title.
    QChar key;      // null: toolKey(tool)
    QString name;   // "": toolName(tool); the tool bar's action is "tool-<name>"
    QString title;  // "": toolTitle(tool)
    /// A key that steps the "choice" option `cycleOption` to its next value (the label of the
    /// next scribble). An option of kind "choice" lists "values": [{"value", "label"}].
    QChar cycleKey;
    std::string cycleOption;
    /// A gesture that changes the document otherwise than by adding an item of `kind` (a motion
    /// drawn from an object sets that object's motion): the edit, or an error for the status
    /// line (nothing changes then).
    std::function<Expected<DocumentEdit>(const Gesture& g, const LoadedDocument& doc)> edit;
    /// A lasso binding with an `edit` that also takes a click: `edit` gets one point.
    bool clicks = false;
    /// Held at the press with the select tool (V), these modifiers make the drag this binding's
    /// gesture for once (retime: Alt+drag an object along its motion retimes it); the select tool
    /// is back when the drag ends.
    Qt::KeyboardModifiers dragModifiers = Qt::NoModifier;
    /// Drawn over the gesture in progress, in widget coordinates through imageToWidget (a patch's
    /// region following the cursor while its source is dragged).
    std::function<void(QPainter& painter, const QTransform& imageToWidget, const LoadedDocument& doc, const Gesture& g)> drawGesture;

    QChar shortcut() const;
    QString toolName() const;
    QString toolTitle() const;
};

/// A preset of a bar graph's values (shutter weights), for `n` bars.
struct ValuesPreset {
    QString label;
    QString description;
    std::vector<float> values;
};

/// A multiplier of the document the page's tool bar edits in stops (EV: the value is 2^EV), such
/// as a light painting's exposure; one undo step per stepping or typing.
struct StopsField {
    std::string pointer;  // "/exposure"
    QString label;
    QString tip;
    double defaultValue = 1.0;  // where the file has none
};

/// A picture a mode draws under the items (light painting's captured light positions), shown or
/// hidden from the page's tool bar. `draw` paints in widget coordinates through imageToWidget
/// (image pixels → widget); it runs on every repaint, so it keeps what is slow to make.
struct OverlayLayer {
    QString id;     // "lights"
    QString label;  // "Light positions"
    QString tip;
    bool shownByDefault = true;
    std::function<void(QPainter& painter, const QTransform& imageToWidget, const LoadedDocument& doc)> draw;
    /// The same for a picture that changes in time: it gets the page's time (the items' time).
    std::function<void(QPainter& painter, const QTransform& imageToWidget, const LoadedDocument& doc, double time)> drawAt;
    /// The tool bar offers the layer's opacity (0–1) beside its toggle; it starts at this.
    bool adjustableOpacity = false;
    double defaultOpacity = 1.0;
};

/// What the probe tool (ToolId::Probe) shows for an image point at the page's time: bars (a
/// pixel's interpolated shutter) in a small graph beside the cursor, with a title and a line of
/// text under it.
struct ProbeReading {
    QString title;
    std::vector<float> values;  // the bars, each in [0, 1]
    QString text;
    QColor colour = QColor(255, 255, 255);
};

/// How a page whose timeline shows the document's own output frames (a shutter's every 8th
/// frame) relates them to the input's: the items' keys and the A slot stay in input frames.
struct OutputTimeline {
    /// The output's length and rate for an input of `inputFrames` frames at `inputFps`.
    std::function<std::pair<int, double>(const nlohmann::json& root, int inputFrames, double inputFps)> clip;
    /// The items' time (input frame, where keys sit) of output frame i.
    std::function<double(const nlohmann::json& root, int outputFrame)> itemTime;
    /// The items' time of input frame f when the timeline shows the input instead (a prepared
    /// clip's time runs k + 1 times faster than the file's frames); empty: f.
    std::function<double(const nlohmann::json& root, int inputFrame)> itemTimeOfInput;
    /// The input frame the A slot shows at an items' time; empty: the time rounded.
    std::function<int(const nlohmann::json& root, double itemTime)> inputFrameOf;
    /// The document rendering the output at an items' time as its output frame 0, for the
    /// preview while the timeline shows the input.
    std::function<nlohmann::json(const nlohmann::json& root, double itemTime)> rootAtTime;
};

/// What a new document of a mode asks about its input when it is made (a clip's source shutter
/// angle): the question, its answers for this input (the first is the default), and what the
/// chosen answer writes into the new document. Cancelling makes no document.
struct NewDocumentQuestion {
    QString title;
    std::function<QStringList(const std::string& inputPath)> answers;
    std::function<void(nlohmann::json& root, int answer, const std::string& inputPath)> apply;
};

/// A row the outliner shows for something the mode derives from the document rather than an
/// item of it (motion blur's segmented layers and their components); selecting it selects
/// `item` when it has one. `depth` 1 nests it under the group's last row of depth 0.
struct DerivedRow {
    QString name;
    QColor colour;
    QString tip;
    std::optional<ItemRef> item;
    int depth = 0;
};
struct DerivedGroup {
    QString title;
    std::vector<DerivedRow> rows;
};

/// A file the page imports into its document (File › Import…): a layer's mask, a drawing. The
/// user picks the file (of `filter`) and, when `choices` are given, one of them (the layer);
/// `apply` makes the edit, or an error naming what is wrong with the file.
struct ImportAction {
    QString label;        // "Layer mask"
    QString filter;       // "Images (*.png *.tif *.exr)"
    QString choiceTitle;  // "Layer"
    QStringList choices;  // "Layer 1" ... ; empty: none to choose
    std::function<Expected<DocumentEdit>(const std::string& file, int choice, const LoadedDocument& doc)> apply;
};

/// A button the inspector shows for a selected item of `kind` (light painting: animate a light
/// along this stroke). `label` may depend on the item (a toggle's two states).
struct ItemAction {
    QString id;    // the button is "action-<id>"
    QString kind;
    std::function<QString(const ItemRef& item, const LoadedDocument& doc)> label;
    QString tip;
    std::function<Expected<DocumentEdit>(const ItemRef& item, const LoadedDocument& doc)> apply;
    /// Instead of an edit, work on the page's worker with a progress bar and Cancel (retime's
    /// Track: the object's masks through the clip); the page refreshes what it shows after it.
    std::function<Status(const ItemRef& item, const LoadedDocument& doc, Progress& progress)> job;
    QString jobTitle;  // "Tracking the object"
    /// A key on the page that triggers the action for the selected item (with Ctrl: `ctrlKey`).
    QChar key;
    bool ctrlKey = false;
};

/// A panel the inspector shows above a selected item's fields (retime's time-map curve); made
/// again whenever the inspector is rebuilt, so it reads the document as it is.
struct ItemPanel {
    QString kind;
    std::function<QWidget*(EditSession* session, const ItemRef& item, const LoadedDocument& doc)> make;
};

/// A window of the page's own (retime's mismatch volume), toggled from its tool bar; made the
/// first time it is shown.
struct PageWindow {
    QString id;  // the tool bar's action is "window-<id>"
    QString label;
    QString tip;
    std::function<QWidget*(EditSession* session)> make;
};

/// A row under the timeline's ruler with a value per timeline frame (0…1: a bar's height), in a
/// colour: retime's tracked masks per object, the frames' hole areas.
struct TimelineStrip {
    QString label;
    QColor colour;
    std::vector<float> values;
};

/// A renderer a page keeps for its timeline's frames (a shutter's caches across playback and
/// edits), used instead of the mode's render when the spec gives one. Its frame must be the
/// render's (the command line's) frame. Used on the worker thread, one frame at a time.
class FrameRenderer {
public:
    virtual ~FrameRenderer() = default;
    /// Output frame `frame` of the document, linear float.
    virtual Expected<Image> render(const LoadedDocument& doc, int frame, const RenderOptions& options, Progress& progress) = 0;
    /// A quicker, incomplete frame for playback and scrubbing (retime's early preview: the
    /// objects over the background, holes black); the page shows render() when idle.
    virtual Expected<Image> renderQuick(const LoadedDocument& doc, int frame, const RenderOptions& options, Progress& progress) {
        return render(doc, frame, options, progress);
    }
    /// What the last frame cost ("weighted sum", "coefficients, weights, ..."), for the label and tests.
    virtual std::string lastUpdate() const = 0;
};

struct EditorSpec {
    /// The studio page documents of this mode open on, when it is not the mode's own ("" → own).
    QString page;
    std::vector<StopsField> stopsFields;
    std::vector<OverlayLayer> overlays;
    /// Presets the inspector's bar graphs offer (values in [0, 1]) for a count of bars.
    std::function<std::vector<ValuesPreset>(int count)> valuesPresets;
    std::vector<ItemKind> kinds;
    std::vector<ToolBinding> tools;
    std::vector<ImportAction> imports;
    std::vector<ItemAction> itemActions;
    std::vector<ItemPanel> itemPanels;
    std::vector<PageWindow> pageWindows;
    /// The outliner's groups of derived rows, after the kinds' (may be empty).
    std::function<std::vector<DerivedGroup>(const LoadedDocument& doc)> derivedRows;
    /// Called once by each page with a function that refreshes what it shows of the mode's
    /// derived state (overlays, derived rows), for state that changes without an edit (a
    /// selection whose segmentation finished); the function may be called from any thread.
    std::function<void(std::function<void()> refresh)> subscribe;
    /// The timeline's length and rate when the document's output is a clip of its own (a light
    /// painting's animation): the preview then renders the output frame at the timeline's frame.
    std::function<std::optional<std::pair<int, double>>(const nlohmann::json& root)> outputClip;
    /// The item a click at an image point selects when no item's drawn geometry is under it (an
    /// object's segmented region); may be empty.
    std::function<std::optional<ItemRef>(const LoadedDocument& doc, QPointF imagePoint)> pick;
    /// The timeline shows output frames of the document's own (see OutputTimeline); unset: the
    /// input's frames (or outputClip's).
    std::optional<OutputTimeline> outputTimeline;
    std::optional<NewDocumentQuestion> newDocumentQuestion;
    /// Strips under the timeline (empty: none); `frames` is the timeline's length. They are read
    /// again after edits, at frame changes and when the spec's subscribe refresh is called.
    std::function<std::vector<TimelineStrip>(const LoadedDocument& doc, int frames)> timelineStrips;
    /// Makes the page's FrameRenderer (empty: every timeline frame is a one-frame render).
    std::function<std::unique_ptr<FrameRenderer>()> frameRenderer;
    /// The renderer has a quick frame (FrameRenderer::renderQuick): the page uses it while
    /// playing, and its tool bar's toggle (this label) shows it always.
    QString quickPreviewLabel;
    /// The probe tool's reading at an image point and time (the tool is offered when set; key I
    /// is the timeline's in mark, so the probe answers to the binding's key).
    std::function<std::optional<ProbeReading>(const LoadedDocument& doc, QPointF imagePoint, double time)> probe;
    const ItemKind* kind(const QString& id) const;
    /// The first binding of a gesture.
    const ToolBinding* binding(ToolId t) const;
};

/// Register the spec of a document mode (app/editors/<mode>/ does it at start-up; tests too).
void registerEditorSpec(const QString& mode, EditorSpec spec);
const EditorSpec* editorSpec(const QString& mode);

// A kind's pointer may hold one "*": the kind then lives in every item of a list, e.g.
// "/objects/*/scribbles" (each object's scribbles) or "/objects/*/rect" (a single rectangle per
// object); "*" stands for the parent item's index.
bool isNested(const ItemKind& k);
/// The list the parents are items of ("/objects"); "" for a kind that is not nested.
std::string parentListPointer(const ItemKind& k);
/// How many parents a nested kind has in the document (1 for a kind that is not nested).
int parentCount(const ItemKind& k, const nlohmann::json& root);
/// The pointer of the kind's list (or single item) in one parent ("/objects/2/scribbles").
std::string listPointer(const ItemKind& k, int parent = -1);
/// The items of a kind present in a document root, in list order (of one parent when nested).
int itemCount(const ItemKind& k, const nlohmann::json& root, int parent = -1);
/// Every item of a kind, parent by parent.
QList<ItemRef> itemsOf(const ItemKind& k, const nlohmann::json& root);
/// The JSON pointer of an item ("/scribbles/3", or the kind's pointer for a single item).
std::string itemPointer(const ItemKind& k, int index, int parent = -1);
/// The item's name: its `nameKey` field, or the kind's title in the singular and its number.
QString itemName(const ItemKind& k, const nlohmann::json& item, int index);

// Ready-made layouts ----------------------------------------------------------------------------

/// [[x, y], ...] or [{"x": x, "y": y, ...}, ...] → points; anything else → none.
std::vector<QPointF> pointsFromJson(const nlohmann::json& j);
/// Points as [[x, y], ...], rounded to 1/1000 px so saved files stay readable.
nlohmann::json pointsToJson(const std::vector<QPointF>& p);

/// Items `{pointsKey: [[x, y], ...], widthKey: w}` in a list: brush strokes, scribbles, paths.
/// `closed` reads them as polygons (lassos). widthKey "" for items without a width.
ItemKind pointListKind(QString id, QString title, std::string pointer, std::string pointsKey = "points",
                       std::string widthKey = "width_px", bool closed = false);
/// Items whose point list holds objects `{"x": x, "y": y, ...}` (control points with more fields:
/// a moved point keeps its other fields; new points copy the template's first point's fields).
ItemKind pointObjectListKind(QString id, QString title, std::string pointer, std::string pointsKey = "points");
/// Rectangles `[x0, y0, x1, y1]`, under `rectKey` of each list item, or the item itself when
/// rectKey is "" (and `single`: one rectangle at `pointer`).
/// `xywh`: stored as [x, y, w, h] instead; `integers`: whole pixels (rounded), for documents
/// that read them as whole numbers.
ItemKind rectKind(QString id, QString title, std::string pointer, std::string rectKey = "", bool single = false,
                  bool xywh = false, bool integers = false);
/// Items keyed in time: `{"keys": [{"t": frame, "points": [[x, y], ...], "interp": "linear"}, ...]}`.
/// The shape at a frame interpolates the keys point by point (core/keyframes, a Shape track);
/// writing a geometry at a frame sets the key there, inserting one (from the shown shape) when
/// the frame has none, so a drag at a new frame is an automatic key.
ItemKind keyedShapeKind(QString id, QString title, std::string pointer, Shape shape, std::string keysKey = "keys",
                        std::string timeKey = "t", std::string pointsKey = "points", std::string interpKey = "interp");

/// The colour an item is drawn and listed with: its kind's `colour`, else one of a palette by the
/// kind's place in the spec.
QColor itemColour(const ItemKind& k, const nlohmann::json& item, int kindIndex);

/// The frame of every key of an item's keyed property (empty when the kind has none).
std::vector<double> keyTimes(const ItemKind& k, const nlohmann::json& item);

}  // namespace tl::app::editing
