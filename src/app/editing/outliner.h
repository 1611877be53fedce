#pragma once
// The outliner: the document's items as a tree, one branch per kind the mode declares (strokes,
// objects, shutters...), each item with its name (renamed in place where the kind has a name
// field), its colour swatch, a visibility and a lock switch. Items are reordered by drag within
// their kind where order matters; the context menu duplicates and deletes. The selection is the
// session's, shared with the viewport both ways.
#include <QTreeWidget>

#include "app/editing/edit_model.h"

namespace tl::app::editing {

class EditSession;

class Outliner : public QTreeWidget {
    Q_OBJECT
public:
    enum Column { NameColumn = 0, VisibleColumn = 1, LockColumn = 2 };
    explicit Outliner(EditSession* session, QWidget* parent = nullptr);

    /// The row of an item (for tests), or null.
    QTreeWidgetItem* rowOf(const ItemRef& r) const;

protected:
    void dropEvent(QDropEvent* e) override;
    void contextMenuEvent(QContextMenuEvent* e) override;
    void keyPressEvent(QKeyEvent* e) override;

private:
    void rebuild();
    void syncSelection();
    void selectionFromTree();
    void rowChanged(QTreeWidgetItem* row, int column);
    static ItemRef refOf(const QTreeWidgetItem* row);

    EditSession* m_session;
    bool m_updating = false;
    bool m_inRowChange = false;   // inside a row's own edit (rowChanged)
    bool m_rebuildQueued = false;
};

}  // namespace tl::app::editing
