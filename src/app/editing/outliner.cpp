#include "app/editing/outliner.h"

#include <QContextMenuEvent>
#include <QPointer>
#include <QScopeGuard>
#include <QTimer>
#include <QDropEvent>
#include <QHeaderView>
#include <QMenu>
#include <QPainter>

#include "app/editing/edit_session.h"
#include "app/project.h"

namespace tl::app::editing {

namespace {
constexpr int kRefRole = Qt::UserRole + 1;   // "kind|index" of an item row
constexpr int kKindRole = Qt::UserRole + 2;  // kind id of a branch row

QIcon swatch(QColor c) {
    QPixmap px(12, 12);
    px.fill(Qt::transparent);
    QPainter p(&px);
    p.setRenderHint(QPainter::Antialiasing);
    p.setPen(QColor(0, 0, 0, 160));
    p.setBrush(c);
    p.drawRoundedRect(QRectF(0.5, 0.5, 11, 11), 2, 2);
    return QIcon(px);
}

}  // namespace

Outliner::Outliner(EditSession* session, QWidget* parent) : QTreeWidget(parent), m_session(session) {
    setColumnCount(3);
    setHeaderLabels({"Item", "Show", "Lock"});
    header()->setStretchLastSection(false);
    header()->setSectionResizeMode(NameColumn, QHeaderView::Stretch);
    header()->setSectionResizeMode(VisibleColumn, QHeaderView::ResizeToContents);
    header()->setSectionResizeMode(LockColumn, QHeaderView::ResizeToContents);
    setSelectionMode(QAbstractItemView::ExtendedSelection);
    setDragDropMode(QAbstractItemView::InternalMove);
    setEditTriggers(QAbstractItemView::DoubleClicked | QAbstractItemView::EditKeyPressed);
    setRootIsDecorated(true);
    setUniformRowHeights(true);
    connect(this, &QTreeWidget::itemSelectionChanged, this, &Outliner::selectionFromTree);
    connect(this, &QTreeWidget::itemChanged, this, &Outliner::rowChanged);
    connect(session, &EditSession::selectionChanged, this, &Outliner::syncSelection);
    connect(session, &EditSession::viewStateChanged, this, &Outliner::rebuild);
    connect(session->project(), &Project::changed, this, &Outliner::rebuild);
    if (const EditorSpec* spec = session->spec(); spec && spec->subscribe && spec->derivedRows)
        spec->subscribe([self = QPointer<Outliner>(this)] {
            if (self) QMetaObject::invokeMethod(self, [self] { if (self) self->rebuild(); }, Qt::QueuedConnection);
        });
    rebuild();
}

ItemRef Outliner::refOf(const QTreeWidgetItem* row) {
    const QString v = row ? row->data(NameColumn, kRefRole).toString() : QString();
    if (v.isEmpty()) return {};
    return {v.section('|', 0, 0), v.section('|', 1, 1).toInt(), v.section('|', 2, 2).toInt()};
}

QTreeWidgetItem* Outliner::rowOf(const ItemRef& r) const {
    for (int i = 0; i < topLevelItemCount(); ++i) {
        QTreeWidgetItem* branch = topLevelItem(i);
        for (int j = 0; j < branch->childCount(); ++j)
            if (refOf(branch->child(j)) == r) return branch->child(j);
    }
    return nullptr;
}

void Outliner::rebuild() {
    if (m_updating) return;
    if (m_inRowChange) {
        // The change came from a row's own editor (a Show or Lock box toggled, a name typed):
        // the tree is still inside that item's event, and clearing it now would delete the item
        // under it. Once the event is over.
        if (!m_rebuildQueued) {
            m_rebuildQueued = true;
            QTimer::singleShot(0, this, [this] {
                m_rebuildQueued = false;
                rebuild();
            });
        }
        return;
    }
    m_updating = true;
    const QSignalBlocker block(this);
    clear();
    const EditorSpec* spec = m_session->spec();
    if (spec) {
        int kindIndex = 0;
        for (const ItemKind& k : spec->kinds) {
            auto* branch = new QTreeWidgetItem(this, {k.title});
            branch->setData(NameColumn, kKindRole, k.id);
            branch->setFlags(Qt::ItemIsEnabled | Qt::ItemIsDropEnabled);
            QFont f = branch->font(NameColumn);
            f.setBold(true);
            branch->setFont(NameColumn, f);
            for (const ItemRef& r : itemsOf(k, m_session->project()->root())) {
                auto* row = new QTreeWidgetItem(branch, {m_session->name(r)});
                row->setData(NameColumn, kRefRole, QString("%1|%2|%3").arg(k.id).arg(r.index).arg(r.parent));
                row->setIcon(NameColumn, swatch(m_session->colour(r, kindIndex)));
                Qt::ItemFlags flags = Qt::ItemIsEnabled | Qt::ItemIsSelectable | Qt::ItemIsUserCheckable;
                if (!k.nameKey.empty()) flags |= Qt::ItemIsEditable;
                if (k.ordered && !k.single) flags |= Qt::ItemIsDragEnabled;
                row->setFlags(flags);
                row->setCheckState(VisibleColumn, m_session->isHidden(r) ? Qt::Unchecked : Qt::Checked);
                row->setCheckState(LockColumn, m_session->isLocked(r) ? Qt::Checked : Qt::Unchecked);
                row->setToolTip(NameColumn, QString::fromStdString(itemPointer(k, r.index, r.parent)));
            }
            branch->setExpanded(true);
            ++kindIndex;
        }
        // What the mode derives (segmented layers): read-only rows, an item's selects it.
        if (spec->derivedRows)
            for (const DerivedGroup& g : spec->derivedRows(m_session->project()->loaded())) {
                auto* branch = new QTreeWidgetItem(this, {g.title});
                branch->setFlags(Qt::ItemIsEnabled);
                QFont f = branch->font(NameColumn);
                f.setBold(true);
                branch->setFont(NameColumn, f);
                QTreeWidgetItem* parent = branch;
                for (const DerivedRow& d : g.rows) {
                    auto* row = new QTreeWidgetItem(d.depth > 0 ? parent : branch, {d.name});
                    if (d.depth == 0) parent = row;
                    row->setIcon(NameColumn, swatch(d.colour));
                    row->setToolTip(NameColumn, d.tip);
                    row->setFlags(d.item ? Qt::ItemIsEnabled | Qt::ItemIsSelectable : Qt::ItemIsEnabled);
                    if (d.item) row->setData(NameColumn, kRefRole, QString("%1|%2|%3").arg(d.item->kind).arg(d.item->index).arg(d.item->parent));
                    row->setExpanded(true);
                }
                branch->setExpanded(true);
            }
    }
    m_updating = false;
    syncSelection();
}

void Outliner::syncSelection() {
    if (m_updating) return;
    m_updating = true;
    const QSignalBlocker block(this);
    clearSelection();
    for (const ItemRef& r : m_session->selection())
        if (QTreeWidgetItem* row = rowOf(r)) {
            row->setSelected(true);
            scrollToItem(row);
        }
    m_updating = false;
}

void Outliner::selectionFromTree() {
    if (m_updating) return;
    QList<ItemRef> sel;
    for (QTreeWidgetItem* row : selectedItems()) {
        const ItemRef r = refOf(row);
        if (!r.kind.isEmpty() && !m_session->isLocked(r)) sel.push_back(r);
    }
    m_updating = true;
    m_session->setSelection(sel);
    m_updating = false;
}

void Outliner::rowChanged(QTreeWidgetItem* row, int column) {
    if (m_updating) return;
    const ItemRef r = refOf(row);
    if (r.kind.isEmpty()) return;
    m_inRowChange = true;
    const auto done = qScopeGuard([this] { m_inRowChange = false; });
    if (column == VisibleColumn) m_session->setHidden(r, row->checkState(VisibleColumn) != Qt::Checked);
    else if (column == LockColumn) m_session->setLocked(r, row->checkState(LockColumn) == Qt::Checked);
    else if (column == NameColumn && row->text(NameColumn) != m_session->name(r)) m_session->rename(r, row->text(NameColumn));
}

void Outliner::dropEvent(QDropEvent* e) {
    // Reordering stays inside the item's kind: the drop names the row it lands on (or its kind's
    // branch, for the end), and the session moves the item there as one undo step.
    QTreeWidgetItem* dragged = currentItem();
    const ItemRef r = refOf(dragged);
    QTreeWidgetItem* target = itemAt(e->position().toPoint());
    e->setDropAction(Qt::IgnoreAction);
    e->accept();
    if (r.kind.isEmpty() || !target) return;
    int to = -1;
    const ItemRef t = refOf(target);
    if (!t.kind.isEmpty() && t.kind == r.kind && t.parent == r.parent) {
        to = t.index;
        const QRect rect = visualItemRect(target);
        if (e->position().y() > rect.center().y() && t.index < r.index) ++to;
        if (e->position().y() < rect.center().y() && t.index > r.index) --to;
    } else if (target->data(NameColumn, kKindRole).toString() == r.kind && r.parent < 0) {
        to = target->childCount() - 1;
    }
    if (to >= 0 && to != r.index) m_session->moveItem(r, to);
}

void Outliner::contextMenuEvent(QContextMenuEvent* e) {
    const ItemRef r = refOf(itemAt(e->pos()));
    if (r.kind.isEmpty()) return;
    const ItemKind* k = m_session->kind(r.kind);
    QMenu menu(this);
    if (k && !k->nameKey.empty()) menu.addAction("Rename", this, [this, r] { editItem(rowOf(r), NameColumn); });
    if (k && !k->single) menu.addAction("Duplicate", this, [this, r] { m_session->duplicate(r); });
    if (k && k->ordered && !k->single) {
        menu.addAction("Move up", this, [this, r] { m_session->moveItem(r, std::max(0, r.index - 1)); });
        menu.addAction("Move down", this, [this, r] { m_session->moveItem(r, r.index + 1); });
    }
    menu.addSeparator();
    menu.addAction("Delete", this, [this, r] { m_session->removeItems({r}); });
    menu.exec(e->globalPos());
}

void Outliner::keyPressEvent(QKeyEvent* e) {
    if ((e->key() == Qt::Key_Delete || e->key() == Qt::Key_Backspace) && state() != EditingState &&
        !m_session->selection().isEmpty()) {
        m_session->removeItems(m_session->selection());
        e->accept();
        return;
    }
    QTreeWidget::keyPressEvent(e);
}

}  // namespace tl::app::editing
