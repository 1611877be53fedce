#pragma once
// The editing state of one open project, shared by the viewport's tools, the outliner, the
// inspector and the keyframe lanes: the mode's EditorSpec, the selection (items and one control
// point), what is hidden or locked (view state of this session: hidden items are neither drawn
// nor rendered in the preview; the saved file keeps them), the frame the tools edit at, and the
// edits themselves. Every edit is one undo step on the project's stack: a SetFieldCommand holding
// the kind's JSON before and after; edits that share a gesture id (one drag) merge.
#include <QList>
#include <QObject>
#include <QSet>

#include <functional>

#include <nlohmann/json.hpp>

#include "app/editing/edit_model.h"

namespace tl::app {
class Project;
}

namespace tl::app::editing {

class EditSession : public QObject {
    Q_OBJECT
public:
    EditSession(Project* project, QObject* parent = nullptr);

    Project* project() const { return m_project; }
    /// The mode's spec; null for a mode that declares none (only view tools then).
    const EditorSpec* spec() const { return m_spec; }
    const ItemKind* kind(const QString& id) const { return m_spec ? m_spec->kind(id) : nullptr; }

    /// Every item of the document, kind by kind in the spec's order, each list in its order.
    QList<ItemRef> items() const;
    bool exists(const ItemRef& r) const;
    nlohmann::json item(const ItemRef& r) const;
    /// The item's geometry at the session's frame.
    Geometry geometry(const ItemRef& r) const;
    QString name(const ItemRef& r) const;
    /// The colour it is drawn and listed with (ItemKind::colourIn, colour, or the palette by the
    /// kind's place in the spec, `kindIndex`).
    QColor colour(const ItemRef& r, int kindIndex) const;

    const QList<ItemRef>& selection() const { return m_selection; }
    bool isSelected(const ItemRef& r) const { return m_selection.contains(r); }
    void setSelection(const QList<ItemRef>& items, int point = -1);
    /// The selected control point of the single selected item, or -1.
    int selectedPoint() const { return m_point; }

    bool isHidden(const ItemRef& r) const { return m_hidden.contains(r); }
    bool isLocked(const ItemRef& r) const { return m_locked.contains(r); }
    void setHidden(const ItemRef& r, bool on);
    void setLocked(const ItemRef& r, bool on);

    double frame() const { return m_frame; }
    void setFrame(double f);
    /// Between the timeline's frames and the items' time (where keys sit): the identity, unless
    /// the page's timeline shows output frames of the document's own (EditorSpec::outputTimeline).
    void setTimeMap(std::function<double(double timelineFrame)> itemTime, std::function<double(double itemTime)> timelineFrame);
    /// The timeline's in and out marks (as items' times), for panels that act on a range (a loop).
    void setMarks(std::function<std::pair<double, double>()> marks) { m_marks = std::move(marks); }
    std::pair<double, double> marks() const { return m_marks ? m_marks() : std::pair<double, double>{0.0, 0.0}; }
    double itemTimeOf(double timelineFrame) const { return m_itemTime ? m_itemTime(timelineFrame) : timelineFrame; }
    double timelineFrameOf(double itemTime) const { return m_timelineFrame ? m_timelineFrame(itemTime) : itemTime; }

    // Edits, each one undo step (gesture ids merge the steps of one drag).
    /// Replace one item by `after` (a move, a reshape, a field edit).
    void replaceItem(const ItemRef& r, const nlohmann::json& after, int gesture = 0);
    /// Replace several items of possibly different kinds at once (a multi-selection move).
    void replaceItems(const QList<ItemRef>& refs, const QList<nlohmann::json>& after, int gesture = 0);
    /// Append a new item of a kind (a single kind's item replaces it); selects it. A nested kind
    /// goes into `parent` (ItemRef::parent); see activeParent.
    ItemRef addItem(const QString& kind, const nlohmann::json& item, int parent = -1);
    /// The parent a new item of a nested kind goes into: the selected item's (the selected
    /// parent itself, or the parent of a selected sibling), else the last one selected, else
    /// the only one; −1 when there is none to choose (the tool then asks for a selection).
    int activeParent(const ItemKind& k) const;
    void removeItems(const QList<ItemRef>& refs);
    ItemRef duplicate(const ItemRef& r);
    /// Move an item to another place in its kind's list (order matters: back to front).
    void moveItem(const ItemRef& r, int toIndex);
    void rename(const ItemRef& r, const QString& name);
    /// A tool's edit of the document (ToolBinding::edit): one undo step; selects edit.select.
    void apply(const DocumentEdit& edit);
    /// Set a key of the item's keyed property at the session's frame from the shown geometry.
    void setKeyHere(const ItemRef& r);

    /// The document a preview renders: the root without its hidden items.
    nlohmann::json previewRoot() const;

signals:
    void selectionChanged();
    /// An applied edit asks for an item action's job (DocumentEdit::thenRun).
    void jobRequested(const QString& actionId, const tl::app::editing::ItemRef& item);
    /// Hidden, locked or the frame changed: redraw.
    void viewStateChanged();
    void frameChanged(double frame);

private:
    nlohmann::json list(const ItemKind& k, int parent) const;
    /// `reordered`: the same items in a new order (a kind's orderPointer list then follows it).
    void setList(const ItemKind& k, int parent, const nlohmann::json& after, const QString& text, int gesture = 0,
                 bool reordered = false);
    void documentChanged();
    /// Index bookkeeping of the view state after items of one list moved: `map` gives an old
    /// index's new one (−1: removed).
    void remap(const QString& kind, int parent, const std::function<int(int)>& map);
    /// Items per list, to notice edits from outside (undo) that change a list's length.
    std::map<QString, int> counts() const;

    Project* m_project;
    const EditorSpec* m_spec;
    QList<ItemRef> m_selection;
    int m_point = -1;
    QSet<ItemRef> m_hidden, m_locked;
    std::map<QString, int> m_counts;
    std::map<QString, int> m_lastParent;  // the parent last selected, per parent list
    double m_frame = 0.0;
    std::function<double(double)> m_itemTime, m_timelineFrame;
    std::function<std::pair<double, double>()> m_marks;
};

}  // namespace tl::app::editing
