#include "app/editing/edit_session.h"

#include <algorithm>
#include <optional>
#include <functional>
#include <map>
#include <set>

#include "app/commands/set_field.h"
#include "app/project.h"

namespace tl::app::editing {

using nlohmann::json;

namespace {
QString listKey(const QString& kind, int parent) { return kind + "|" + QString::number(parent); }
}  // namespace

EditSession::EditSession(Project* project, QObject* parent)
    : QObject(parent), m_project(project), m_spec(editorSpec(project->mode())) {
    m_counts = counts();
    connect(project, &Project::changed, this, &EditSession::documentChanged);
}

std::map<QString, int> EditSession::counts() const {
    std::map<QString, int> out;
    if (!m_spec) return out;
    for (const ItemKind& k : m_spec->kinds)
        for (int p = isNested(k) ? 0 : -1, np = isNested(k) ? parentCount(k, m_project->root()) : 0; p < np; ++p)
            out[listKey(k.id, p)] = itemCount(k, m_project->root(), p);
    return out;
}

QList<ItemRef> EditSession::items() const {
    QList<ItemRef> out;
    if (!m_spec) return out;
    for (const ItemKind& k : m_spec->kinds) out += itemsOf(k, m_project->root());
    return out;
}

bool EditSession::exists(const ItemRef& r) const {
    const ItemKind* k = kind(r.kind);
    if (!k || (isNested(*k) != (r.parent >= 0))) return false;
    return r.index >= 0 && r.index < itemCount(*k, m_project->root(), r.parent);
}

json EditSession::item(const ItemRef& r) const {
    const ItemKind* k = kind(r.kind);
    return k && exists(r) ? m_project->value(itemPointer(*k, r.index, r.parent)) : json();
}

Geometry EditSession::geometry(const ItemRef& r) const {
    const ItemKind* k = kind(r.kind);
    return k && exists(r) ? k->geometry(item(r), m_frame) : Geometry{};
}

QString EditSession::name(const ItemRef& r) const {
    const ItemKind* k = kind(r.kind);
    if (!k) return {};
    QString n = itemName(*k, item(r), r.index);
    if (r.parent < 0 || !m_spec) return n;
    // A nested item is named after its parent too: "obj1 › Scribble 2".
    for (const ItemKind& p : m_spec->kinds)
        if (!isNested(p) && !p.single && p.pointer == parentListPointer(*k))
            return name({p.id, r.parent, -1}) + " › " + n;
    return QString("%1 › %2").arg(r.parent + 1).arg(n);
}

void EditSession::setSelection(const QList<ItemRef>& items, int point) {
    QList<ItemRef> sel;
    for (const ItemRef& r : items)
        if (exists(r) && !sel.contains(r)) sel.push_back(r);
    const int p = sel.size() == 1 ? point : -1;
    if (sel == m_selection && p == m_point) return;
    m_selection = sel;
    m_point = p;
    // Remember the parent each selection points at, for the next nested item drawn.
    for (const ItemRef& r : sel) {
        const ItemKind* k = kind(r.kind);
        if (!k) continue;
        if (r.parent >= 0) m_lastParent[QString::fromStdString(parentListPointer(*k))] = r.parent;
        else if (!k->single) m_lastParent[QString::fromStdString(k->pointer)] = r.index;
    }
    emit selectionChanged();
}

int EditSession::activeParent(const ItemKind& k) const {
    if (!isNested(k)) return -1;
    const std::string parents = parentListPointer(k);
    const int n = parentCount(k, m_project->root());
    for (const ItemRef& r : m_selection) {
        const ItemKind* rk = kind(r.kind);
        if (!rk) continue;
        if (r.parent >= 0 && parentListPointer(*rk) == parents) return r.parent;
        if (r.parent < 0 && !rk->single && rk->pointer == parents) return r.index;
    }
    auto it = m_lastParent.find(QString::fromStdString(parents));
    if (it != m_lastParent.end() && it->second < n) return it->second;
    return n == 1 ? 0 : -1;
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

QColor EditSession::colour(const ItemRef& r, int kindIndex) const {
    const ItemKind* k = kind(r.kind);
    if (!k) return {};
    if (k->colourIn) return k->colourIn(m_project->root(), r);
    return itemColour(*k, item(r), kindIndex);
}

void EditSession::setTimeMap(std::function<double(double)> itemTime, std::function<double(double)> timelineFrame) {
    m_itemTime = std::move(itemTime);
    m_timelineFrame = std::move(timelineFrame);
    emit viewStateChanged();
}

void EditSession::setFrame(double f) {
    if (f == m_frame) return;
    m_frame = f;
    emit frameChanged(f);
    emit viewStateChanged();
}

json EditSession::list(const ItemKind& k, int parent) const { return m_project->value(listPointer(k, parent)); }

void EditSession::setList(const ItemKind& k, int parent, const json& after, const QString& text, int gesture,
                          bool reordered) {
    const std::string pointer = listPointer(k, parent);
    std::optional<json> order;
    if (!k.orderPointer.empty() && !k.nameKey.empty() && after.is_array()) {
        // The names' list follows the items: the new order after a reorder; else the old order
        // without the names that went, and the new names at its end.
        std::vector<std::string> names;
        for (const json& item : after)
            if (item.is_object() && item.value(k.nameKey, json()).is_string()) names.push_back(item[k.nameKey]);
        const json old = m_project->value(k.orderPointer);
        json o = json::array();
        if (reordered) {
            for (const std::string& n : names) o.push_back(n);
            order = o;
        } else if (old.is_array() && !old.empty()) {
            for (const json& n : old)
                if (n.is_string() && std::find(names.begin(), names.end(), n.get<std::string>()) != names.end()) o.push_back(n);
            for (const std::string& n : names)
                if (std::find(o.begin(), o.end(), json(n)) == o.end()) o.push_back(n);
            if (o != old) order = o;
        }
    }
    if (order) m_project->undoStack()->beginMacro(text);
    auto* c = new SetFieldCommand(m_project, pointer, m_project->value(pointer), after, order ? 0 : gesture);
    c->setText(text);
    m_project->undoStack()->push(c);
    if (order) {
        auto* o = new SetFieldCommand(m_project, k.orderPointer, m_project->value(k.orderPointer), *order);
        o->setText(text);
        m_project->undoStack()->push(o);
        m_project->undoStack()->endMacro();
    }
}

void EditSession::apply(const DocumentEdit& edit) {
    std::vector<std::pair<std::string, json>> changed;
    for (const auto& [pointer, value] : edit.values)
        if (m_project->value(pointer) != value) changed.emplace_back(pointer, value);
    if (changed.empty()) return;
    const QString text = edit.text.isEmpty() ? QString("Edit") : edit.text;
    if (changed.size() > 1) m_project->undoStack()->beginMacro(text);
    for (const auto& [pointer, value] : changed) {
        auto* c = new SetFieldCommand(m_project, pointer, m_project->value(pointer), value, newGestureId());
        c->setText(text);
        m_project->undoStack()->push(c);
    }
    if (changed.size() > 1) m_project->undoStack()->endMacro();
    if (edit.select) setSelection({*edit.select});
    if (edit.thenRun) emit jobRequested(edit.thenRun->first, edit.thenRun->second);
}

void EditSession::replaceItem(const ItemRef& r, const json& after, int gesture) { replaceItems({r}, {after}, gesture); }

void EditSession::replaceItems(const QList<ItemRef>& refs, const QList<json>& after, int gesture) {
    // One command per list touched; several lists go in a macro (one undo step all the same).
    std::map<std::pair<QString, int>, json> lists;
    for (int i = 0; i < refs.size(); ++i) {
        const ItemKind* k = kind(refs[i].kind);
        if (!k || !exists(refs[i])) continue;
        const auto key = std::make_pair(k->id, refs[i].parent);
        if (!lists.count(key)) lists[key] = list(*k, refs[i].parent);
        if (k->single) lists[key] = after[i];
        else lists[key][std::size_t(refs[i].index)] = after[i];
    }
    if (lists.empty()) return;
    const QString text = refs.size() == 1 ? "Edit " + name(refs[0]) : QString("Edit %1 items").arg(refs.size());
    const bool macro = lists.size() > 1;
    if (macro) m_project->undoStack()->beginMacro(text);
    for (auto& [key, l] : lists)
        if (l != list(*kind(key.first), key.second)) setList(*kind(key.first), key.second, l, text, macro ? 0 : gesture);
    if (macro) m_project->undoStack()->endMacro();
}

ItemRef EditSession::addItem(const QString& kindId, const json& item, int parent) {
    const ItemKind* k = kind(kindId);
    if (!k) return {};
    if (isNested(*k) && (parent < 0 || parent >= parentCount(*k, m_project->root()))) return {};
    if (!isNested(*k)) parent = -1;
    ItemRef r{kindId, 0, parent};
    json l = list(*k, parent);
    json fresh = item;
    if (!k->nameKey.empty() && fresh.is_object() && fresh.contains(k->nameKey) && fresh[k->nameKey].is_string() && l.is_array()) {
        // Names are ids: a new item's must be free in its list ("obj" → "obj-2").
        std::set<std::string> taken;
        for (const json& e : l)
            if (e.is_object() && e.contains(k->nameKey) && e[k->nameKey].is_string()) taken.insert(e[k->nameKey].get<std::string>());
        const std::string base = fresh[k->nameKey].get<std::string>();
        for (int n = 2; taken.count(fresh[k->nameKey].get<std::string>()); ++n) fresh[k->nameKey] = base + "-" + std::to_string(n);
    }
    if (k->single) {
        l = fresh;
    } else {
        if (!l.is_array()) l = json::array();
        r.index = int(l.size());
        l.push_back(fresh);
    }
    QString singular = itemName(*k, json(), -1).section(' ', 0, 0);
    m_counts[listKey(kindId, parent)] = k->single ? 1 : int(l.size());
    setList(*k, parent, l, "Add " + singular.toLower());
    setSelection({r});
    return r;
}

void EditSession::removeItems(const QList<ItemRef>& refs) {
    std::map<std::pair<QString, int>, std::vector<int>> byList;
    for (const ItemRef& r : refs)
        if (exists(r)) byList[{r.kind, r.parent}].push_back(r.index);
    if (byList.empty()) return;
    const QString text = refs.size() == 1 ? "Delete " + name(refs[0]) : QString("Delete %1 items").arg(refs.size());
    setSelection({});
    m_project->undoStack()->beginMacro(text);
    for (auto& [key, indices] : byList) {
        const ItemKind* k = kind(key.first);
        std::sort(indices.begin(), indices.end());
        const json l = list(*k, key.second);
        json after;
        if (!k->single) {
            after = json::array();
            for (int i = 0; i < int(l.size()); ++i)
                if (!std::binary_search(indices.begin(), indices.end(), i)) after.push_back(l[std::size_t(i)]);
        }
        remap(key.first, key.second, [&](int i) {
            if (std::binary_search(indices.begin(), indices.end(), i)) return -1;
            return i - int(std::lower_bound(indices.begin(), indices.end(), i) - indices.begin());
        });
        m_counts[listKey(key.first, key.second)] = k->single ? 0 : int(after.size());
        setList(*k, key.second, after, text);
    }
    m_project->undoStack()->endMacro();
}

ItemRef EditSession::duplicate(const ItemRef& r) {
    const ItemKind* k = kind(r.kind);
    if (!k || k->single || !exists(r)) return {};
    json copy = item(r);
    json l = list(*k, r.parent);
    if (!k->nameKey.empty() && copy.is_object() && copy.contains(k->nameKey) && copy[k->nameKey].is_string()) {
        // Names are ids: the copy gets a free one ("car" → "car-2").
        std::set<std::string> taken;
        for (const json& e : l)
            if (e.is_object() && e.contains(k->nameKey) && e[k->nameKey].is_string()) taken.insert(e[k->nameKey].get<std::string>());
        const std::string base = copy[k->nameKey].get<std::string>();
        int n = 2;
        while (taken.count(base + "-" + std::to_string(n))) ++n;
        copy[k->nameKey] = base + "-" + std::to_string(n);
    }
    if (k->duplicate) copy = k->duplicate(item(r), copy);
    l.insert(l.begin() + r.index + 1, copy);
    remap(r.kind, r.parent, [&](int i) { return i > r.index ? i + 1 : i; });
    m_counts[listKey(r.kind, r.parent)] = int(l.size());
    setList(*k, r.parent, l, "Duplicate " + name(r));
    const ItemRef d{r.kind, r.index + 1, r.parent};
    setSelection({d});
    return d;
}

void EditSession::moveItem(const ItemRef& r, int to) {
    const ItemKind* k = kind(r.kind);
    if (!k || k->single || !exists(r)) return;
    json l = list(*k, r.parent);
    to = std::clamp(to, 0, int(l.size()) - 1);
    if (to == r.index) return;
    json e = l[std::size_t(r.index)];
    l.erase(l.begin() + r.index);
    l.insert(l.begin() + to, e);
    const int from = r.index;
    remap(r.kind, r.parent, [&](int i) {
        if (i == from) return to;
        if (from < to && i > from && i <= to) return i - 1;
        if (to < from && i >= to && i < from) return i + 1;
        return i;
    });
    setList(*k, r.parent, l, "Reorder " + name(r), 0, true);
    setSelection({{r.kind, to, r.parent}});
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
    if (k->transform) k->transform(e, ShapeTransform{}, m_frame);  // the key as the item is there
    else k->setGeometry(e, k->geometry(e, m_frame), m_frame);
    replaceItem(r, e);
}

json EditSession::previewRoot() const {
    json root = m_project->root();
    if (!m_spec || m_hidden.isEmpty()) return root;
    // Erase the hidden items, the last of each list first, so earlier indices stay valid.
    QList<ItemRef> hidden(m_hidden.begin(), m_hidden.end());
    std::sort(hidden.begin(), hidden.end(), [](const ItemRef& a, const ItemRef& b) { return a.index > b.index; });
    for (const ItemRef& r : hidden) {
        const ItemKind* k = kind(r.kind);
        if (!k || !exists(r)) continue;
        const json::json_pointer p(itemPointer(*k, r.index, r.parent));
        if (!root.contains(p)) continue;
        json& parent = root.at(p.parent_pointer());
        if (parent.is_array()) parent.erase(std::size_t(r.index));
        else parent.erase(p.back());
    }
    return root;
}

void EditSession::remap(const QString& kindId, int parent, const std::function<int(int)>& map) {
    for (QSet<ItemRef>* set : {&m_hidden, &m_locked}) {
        QSet<ItemRef> out;
        for (const ItemRef& r : *set) {
            if (r.kind != kindId || r.parent != parent) {
                out.insert(r);
                continue;
            }
            const int i = map(r.index);
            if (i >= 0) out.insert({r.kind, i, r.parent});
        }
        *set = out;
    }
}

void EditSession::documentChanged() {
    if (!m_spec) return;
    // An edit from outside the session (undo, redo, the inspector) that changed a list's length
    // leaves no way to tell which item went: that list's view state starts afresh.
    const std::map<QString, int> now = counts();
    for (const auto& [key, n] : now) {
        auto it = m_counts.find(key);
        if (it == m_counts.end() || it->second != n) remap(key.section('|', 0, 0), key.section('|', 1, 1).toInt(), [](int) { return -1; });
    }
    m_counts = now;
    QList<ItemRef> sel;
    for (const ItemRef& r : m_selection)
        if (exists(r)) sel.push_back(r);
    if (sel != m_selection) setSelection(sel);
    emit viewStateChanged();
}

}  // namespace tl::app::editing
