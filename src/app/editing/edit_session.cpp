#include "app/editing/edit_session.h"

#include <algorithm>
#include <functional>
#include <map>
#include <set>

#include "app/commands/set_field.h"
#include "app/project.h"

namespace tl::app::editing {

using nlohmann::json;

EditSession::EditSession(Project* project, QObject* parent)
    : QObject(parent), m_project(project), m_spec(editorSpec(project->mode())) {
    if (m_spec)
        for (const ItemKind& k : m_spec->kinds) m_counts[k.id] = itemCount(k, m_project->root());
    connect(project, &Project::changed, this, &EditSession::documentChanged);
}

QList<ItemRef> EditSession::items() const {
    QList<ItemRef> out;
    if (!m_spec) return out;
    for (const ItemKind& k : m_spec->kinds) {
        const int n = itemCount(k, m_project->root());
        for (int i = 0; i < n; ++i) out.push_back({k.id, i});
    }
    return out;
}

bool EditSession::exists(const ItemRef& r) const {
    const ItemKind* k = kind(r.kind);
    return k && r.index >= 0 && r.index < itemCount(*k, m_project->root());
}

json EditSession::item(const ItemRef& r) const {
    const ItemKind* k = kind(r.kind);
    return k && exists(r) ? m_project->value(itemPointer(*k, r.index)) : json();
}

Geometry EditSession::geometry(const ItemRef& r) const {
    const ItemKind* k = kind(r.kind);
    return k && exists(r) ? k->geometry(item(r), m_frame) : Geometry{};
}

QString EditSession::name(const ItemRef& r) const {
    const ItemKind* k = kind(r.kind);
    return k ? itemName(*k, item(r), r.index) : QString();
}

void EditSession::setSelection(const QList<ItemRef>& items, int point) {
    QList<ItemRef> sel;
    for (const ItemRef& r : items)
        if (exists(r) && !sel.contains(r)) sel.push_back(r);
    const int p = sel.size() == 1 ? point : -1;
    if (sel == m_selection && p == m_point) return;
    m_selection = sel;
    m_point = p;
    emit selectionChanged();
}

void EditSession::setHidden(const ItemRef& r, bool on) {
    if (on == m_hidden.contains(r)) return;
    if (on) m_hidden.insert(r);
    else m_hidden.remove(r);
    emit viewStateChanged();
}

void EditSession::setLocked(const ItemRef& r, bool on) {
    if (on == m_locked.contains(r)) return;
    if (on) {
        m_locked.insert(r);
        if (isSelected(r)) {
            QList<ItemRef> sel = m_selection;
            sel.removeAll(r);
            setSelection(sel);
        }
    } else {
        m_locked.remove(r);
    }
    emit viewStateChanged();
}

void EditSession::setFrame(double f) {
    if (f == m_frame) return;
    m_frame = f;
    emit frameChanged(f);
    emit viewStateChanged();
}

json EditSession::list(const ItemKind& k) const { return m_project->value(k.pointer); }

void EditSession::setList(const ItemKind& k, const json& after, const QString& text, int gesture) {
    auto* c = new SetFieldCommand(m_project, k.pointer, list(k), after, gesture);
    c->setText(text);
    m_project->undoStack()->push(c);
}

void EditSession::replaceItem(const ItemRef& r, const json& after, int gesture) { replaceItems({r}, {after}, gesture); }

void EditSession::replaceItems(const QList<ItemRef>& refs, const QList<json>& after, int gesture) {
    // One command per kind touched; several kinds go in a macro (one undo step all the same).
    std::map<QString, json> lists;
    for (int i = 0; i < refs.size(); ++i) {
        const ItemKind* k = kind(refs[i].kind);
        if (!k || !exists(refs[i])) continue;
        if (!lists.count(k->id)) lists[k->id] = list(*k);
        if (k->single) lists[k->id] = after[i];
        else lists[k->id][std::size_t(refs[i].index)] = after[i];
    }
    if (lists.empty()) return;
    const QString text = refs.size() == 1 ? "Edit " + name(refs[0]) : QString("Edit %1 items").arg(refs.size());
    const bool macro = lists.size() > 1;
    if (macro) m_project->undoStack()->beginMacro(text);
    for (auto& [id, l] : lists)
        if (l != list(*kind(id))) setList(*kind(id), l, text, macro ? 0 : gesture);
    if (macro) m_project->undoStack()->endMacro();
}

ItemRef EditSession::addItem(const QString& kindId, const json& item) {
    const ItemKind* k = kind(kindId);
    if (!k) return {};
    ItemRef r{kindId, 0};
    json l = list(*k);
    if (k->single) {
        l = item;
    } else {
        if (!l.is_array()) l = json::array();
        r.index = int(l.size());
        l.push_back(item);
    }
    QString singular = itemName(*k, json(), -1).section(' ', 0, 0);
    m_counts[kindId] = k->single ? 1 : int(l.size());
    setList(*k, l, "Add " + singular.toLower());
    setSelection({r});
    return r;
}

void EditSession::removeItems(const QList<ItemRef>& refs) {
    std::map<QString, std::vector<int>> byKind;
    for (const ItemRef& r : refs)
        if (exists(r)) byKind[r.kind].push_back(r.index);
    if (byKind.empty()) return;
    const QString text = refs.size() == 1 ? "Delete " + name(refs[0]) : QString("Delete %1 items").arg(refs.size());
    setSelection({});
    m_project->undoStack()->beginMacro(text);
    for (auto& [id, indices] : byKind) {
        const ItemKind* k = kind(id);
        std::sort(indices.begin(), indices.end());
        json l = list(*k);
        json after;
        if (!k->single) {
            after = json::array();
            for (int i = 0; i < int(l.size()); ++i)
                if (!std::binary_search(indices.begin(), indices.end(), i)) after.push_back(l[std::size_t(i)]);
        }
        remap(id, [&](int i) {
            if (std::binary_search(indices.begin(), indices.end(), i)) return -1;
            return i - int(std::lower_bound(indices.begin(), indices.end(), i) - indices.begin());
        });
        m_counts[id] = k->single ? 0 : int(after.size());
        setList(*k, after, text);
    }
    m_project->undoStack()->endMacro();
}

ItemRef EditSession::duplicate(const ItemRef& r) {
    const ItemKind* k = kind(r.kind);
    if (!k || k->single || !exists(r)) return {};
    json copy = item(r);
    if (!k->nameKey.empty() && copy.is_object() && copy.contains(k->nameKey)) {
        // Names are ids: the copy gets a free one ("car" → "car-2").
        std::set<std::string> taken;
        for (const json& e : list(*k))
            if (e.is_object() && e.contains(k->nameKey) && e[k->nameKey].is_string()) taken.insert(e[k->nameKey].get<std::string>());
        const std::string base = copy[k->nameKey].get<std::string>();
        int n = 2;
        while (taken.count(base + "-" + std::to_string(n))) ++n;
        copy[k->nameKey] = base + "-" + std::to_string(n);
    }
    json l = list(*k);
    l.insert(l.begin() + r.index + 1, copy);
    remap(r.kind, [&](int i) { return i > r.index ? i + 1 : i; });
    m_counts[r.kind] = int(l.size());
    setList(*k, l, "Duplicate " + name(r));
    ItemRef d{r.kind, r.index + 1};
    setSelection({d});
    return d;
}

void EditSession::moveItem(const ItemRef& r, int to) {
    const ItemKind* k = kind(r.kind);
    if (!k || k->single || !exists(r)) return;
    json l = list(*k);
    to = std::clamp(to, 0, int(l.size()) - 1);
    if (to == r.index) return;
    json e = l[std::size_t(r.index)];
    l.erase(l.begin() + r.index);
    l.insert(l.begin() + to, e);
    const int from = r.index;
    remap(r.kind, [&](int i) {
        if (i == from) return to;
        if (from < to && i > from && i <= to) return i - 1;
        if (to < from && i >= to && i < from) return i + 1;
        return i;
    });
    setList(*k, l, "Reorder " + name(r));
    setSelection({{r.kind, to}});
}

void EditSession::rename(const ItemRef& r, const QString& newName) {
    const ItemKind* k = kind(r.kind);
    if (!k || k->nameKey.empty() || !exists(r)) return;
    json e = item(r);
    if (!e.is_object() || newName.trimmed().isEmpty()) return;
    e[k->nameKey] = newName.trimmed().toStdString();
    replaceItem(r, e);
}

void EditSession::setKeyHere(const ItemRef& r) {
    const ItemKind* k = kind(r.kind);
    if (!k || !k->keyed || !exists(r)) return;
    json e = item(r);
    k->setGeometry(e, k->geometry(e, m_frame), m_frame);
    replaceItem(r, e);
}

json EditSession::previewRoot() const {
    json root = m_project->root();
    if (!m_spec || m_hidden.isEmpty()) return root;
    for (const ItemKind& k : m_spec->kinds) {
        const json::json_pointer p(k.pointer);
        if (!root.contains(p)) continue;
        if (k.single) {
            if (m_hidden.contains({k.id, 0})) root.at(p.parent_pointer()).erase(p.back());
            continue;
        }
        json& l = root.at(p);
        if (!l.is_array()) continue;
        for (int i = int(l.size()) - 1; i >= 0; --i)
            if (m_hidden.contains({k.id, i})) l.erase(std::size_t(i));
    }
    return root;
}

void EditSession::remap(const QString& kindId, const std::function<int(int)>& map) {
    for (QSet<ItemRef>* set : {&m_hidden, &m_locked}) {
        QSet<ItemRef> out;
        for (const ItemRef& r : *set) {
            if (r.kind != kindId) { out.insert(r); continue; }
            const int i = map(r.index);
            if (i >= 0) out.insert({r.kind, i});
        }
        *set = out;
    }
}

void EditSession::documentChanged() {
    if (!m_spec) return;
    // An edit from outside the session (undo, redo, the inspector) that changed a kind's count
    // leaves no way to tell which item went: that kind's view state starts afresh.
    for (const ItemKind& k : m_spec->kinds) {
        const int n = itemCount(k, m_project->root());
        if (n != m_counts[k.id]) {
            remap(k.id, [](int) { return -1; });
            m_counts[k.id] = n;
        }
    }
    QList<ItemRef> sel;
    for (const ItemRef& r : m_selection)
        if (exists(r)) sel.push_back(r);
    if (sel != m_selection) setSelection(sel);
    emit viewStateChanged();
}

}  // namespace tl::app::editing
