#include "app/editing/edit_model.h"

#include <cmath>
#include <map>

#include "core/keyframes/track.h"

namespace tl::app::editing {

using nlohmann::json;

const char* toolName(ToolId t) {
    switch (t) {
    case ToolId::Select: return "select";
    case ToolId::Rectangle: return "rectangle";
    case ToolId::Brush: return "brush";
    case ToolId::Erase: return "erase";
    case ToolId::Pen: return "pen";
    case ToolId::Lasso: return "lasso";
    case ToolId::Hand: return "hand";
    case ToolId::Line: return "line";
    case ToolId::Probe: return "probe";
    }
    return "";
}

QChar toolKey(ToolId t) {
    static const char keys[] = {'V', 'R', 'B', 'E', 'P', 'Q', 'H', 'M', 'X'};
    return QChar(keys[int(t)]);
}

QString toolTitle(ToolId t) {
    static const char* titles[] = {"Select", "Rectangle", "Brush", "Erase", "Pen", "Lasso", "Hand", "Line", "Probe"};
    return titles[int(t)];
}

QChar ToolBinding::shortcut() const { return key.isNull() ? toolKey(tool) : key; }
QString ToolBinding::toolName() const { return name.isEmpty() ? QString(editing::toolName(tool)) : name; }
QString ToolBinding::toolTitle() const { return title.isEmpty() ? editing::toolTitle(tool) : title; }

const ItemKind* EditorSpec::kind(const QString& id) const {
    for (const ItemKind& k : kinds)
        if (k.id == id) return &k;
    return nullptr;
}

const ToolBinding* EditorSpec::binding(ToolId t) const {
    for (const ToolBinding& b : tools)
        if (b.tool == t) return &b;
    return nullptr;
}

namespace {
std::map<QString, EditorSpec>& specs() {
    static std::map<QString, EditorSpec> s;
    return s;
}

double round3(double v) { return std::round(v * 1000.0) / 1000.0; }

/// A key time as documents store it: a whole frame as a whole number (read as int or double alike).
json timeJson(double t) { return t == std::floor(t) && std::abs(t) < 1e15 ? json(std::int64_t(t)) : json(t); }

const json* at(const json& root, const std::string& pointer) {
    const json::json_pointer p(pointer);
    return root.contains(p) ? &root.at(p) : nullptr;
}
}  // namespace

void registerEditorSpec(const QString& mode, EditorSpec spec) { specs()[mode] = std::move(spec); }

const EditorSpec* editorSpec(const QString& mode) {
    auto it = specs().find(mode);
    return it == specs().end() ? nullptr : &it->second;
}

bool isNested(const ItemKind& k) { return k.pointer.find("/*") != std::string::npos; }

std::string parentListPointer(const ItemKind& k) {
    const std::size_t star = k.pointer.find("/*");
    return star == std::string::npos ? std::string() : k.pointer.substr(0, star);
}

int parentCount(const ItemKind& k, const json& root) {
    if (!isNested(k)) return 1;
    const json* v = at(root, parentListPointer(k));
    return v && v->is_array() ? int(v->size()) : 0;
}

std::string listPointer(const ItemKind& k, int parent) {
    const std::size_t star = k.pointer.find("/*");
    if (star == std::string::npos) return k.pointer;
    return k.pointer.substr(0, star) + "/" + std::to_string(std::max(parent, 0)) + k.pointer.substr(star + 2);
}

int itemCount(const ItemKind& k, const json& root, int parent) {
    if (isNested(k) && (parent < 0 || parent >= parentCount(k, root))) return 0;
    const json* v = at(root, listPointer(k, parent));
    if (!v || v->is_null()) return 0;
    if (k.single) return 1;
    return v->is_array() ? int(v->size()) : 0;
}

QList<ItemRef> itemsOf(const ItemKind& k, const json& root) {
    QList<ItemRef> out;
    if (!isNested(k)) {
        for (int i = 0, n = itemCount(k, root); i < n; ++i) out.push_back({k.id, i, -1});
        return out;
    }
    for (int p = 0, np = parentCount(k, root); p < np; ++p)
        for (int i = 0, n = itemCount(k, root, p); i < n; ++i) out.push_back({k.id, i, p});
    return out;
}

std::string itemPointer(const ItemKind& k, int index, int parent) {
    const std::string list = listPointer(k, parent);
    return k.single ? list : list + "/" + std::to_string(index);
}

QString itemName(const ItemKind& k, const json& item, int index) {
    if (!k.nameKey.empty() && item.is_object() && item.contains(k.nameKey) && item[k.nameKey].is_string() &&
        !item[k.nameKey].get<std::string>().empty())
        return QString::fromStdString(item[k.nameKey].get<std::string>());
    QString singular = k.title;  // "Scribbles" → "Scribble"
    if (singular.endsWith('s')) singular.chop(1);
    return k.single ? singular : QString("%1 %2").arg(singular).arg(index + 1);
}

std::vector<QPointF> pointsFromJson(const json& j) {
    std::vector<QPointF> out;
    if (!j.is_array()) return out;
    for (const json& p : j) {
        if (p.is_array() && p.size() >= 2 && p[0].is_number() && p[1].is_number())
            out.emplace_back(p[0].get<double>(), p[1].get<double>());
        else if (p.is_object() && p.contains("x") && p.contains("y") && p["x"].is_number() && p["y"].is_number())
            out.emplace_back(p["x"].get<double>(), p["y"].get<double>());
    }
    return out;
}

json pointsToJson(const std::vector<QPointF>& p) {
    json a = json::array();
    for (const QPointF& q : p) a.push_back({round3(q.x()), round3(q.y())});
    return a;
}

ItemKind pointListKind(QString id, QString title, std::string pointer, std::string pointsKey, std::string widthKey,
                       bool closed) {
    ItemKind k;
    k.id = std::move(id);
    k.title = std::move(title);
    k.pointer = std::move(pointer);
    const Shape shape = closed ? Shape::Polygon : Shape::Polyline;
    k.geometry = [pointsKey, widthKey, shape](const json& item, double) {
        Geometry g;
        g.shape = shape;
        if (!item.is_object()) return g;
        g.points = pointsFromJson(item.value(pointsKey, json::array()));
        if (!widthKey.empty() && item.contains(widthKey) && item[widthKey].is_number()) g.width = item[widthKey].get<double>();
        return g;
    };
    k.setGeometry = [pointsKey, widthKey](json& item, const Geometry& g, double) {
        item[pointsKey] = pointsToJson(g.points);
        if (!widthKey.empty() && g.width > 0) item[widthKey] = round3(g.width);
    };
    k.create = [pointsKey, widthKey](const Gesture& g, double) {
        json item = json::object();
        item[pointsKey] = pointsToJson(g.points);
        if (!widthKey.empty() && g.width > 0) item[widthKey] = round3(g.width);
        return item;
    };
    return k;
}

ItemKind pointObjectListKind(QString id, QString title, std::string pointer, std::string pointsKey) {
    ItemKind k;
    k.id = std::move(id);
    k.title = std::move(title);
    k.pointer = std::move(pointer);
    k.pointObjectsKey = pointsKey;
    k.geometry = [pointsKey](const json& item, double) {
        Geometry g;
        if (item.is_object()) g.points = pointsFromJson(item.value(pointsKey, json::array()));
        return g;
    };
    // A reshaped list keeps each point's own fields (colour, intensity...) by index; added
    // points copy their neighbour's.
    k.setGeometry = [pointsKey](json& item, const Geometry& g, double) {
        json old = item.value(pointsKey, json::array());
        json out = json::array();
        for (std::size_t i = 0; i < g.points.size(); ++i) {
            json p = old.is_array() && !old.empty() ? old[std::min(i, old.size() - 1)] : json::object();
            if (!p.is_object()) p = json::object();
            p["x"] = round3(g.points[i].x());
            p["y"] = round3(g.points[i].y());
            out.push_back(std::move(p));
        }
        item[pointsKey] = std::move(out);
    };
    k.create = [pointsKey](const Gesture& g, double) {
        json pts = json::array();
        for (const QPointF& q : g.points) pts.push_back({{"x", round3(q.x())}, {"y", round3(q.y())}});
        return json{{pointsKey, pts}};
    };
    return k;
}

ItemKind rectKind(QString id, QString title, std::string pointer, std::string rectKey, bool single, bool xywh,
                  bool integers) {
    ItemKind k;
    k.id = std::move(id);
    k.title = std::move(title);
    k.pointer = std::move(pointer);
    k.single = single;
    k.ordered = !single;
    k.geometry = [rectKey, xywh](const json& item, double) {
        Geometry g;
        g.shape = Shape::Rect;
        const json& r = rectKey.empty() ? item : (item.is_object() ? item.value(rectKey, json()) : json());
        if (r.is_array() && r.size() == 4) {
            bool numbers = true;
            for (const json& v : r) numbers = numbers && v.is_number();
            const double x = numbers ? r[0].get<double>() : 0, y = numbers ? r[1].get<double>() : 0;
            const double u = numbers ? r[2].get<double>() : 0, v = numbers ? r[3].get<double>() : 0;
            if (numbers) g.points = {QPointF(x, y), xywh ? QPointF(x + u, y + v) : QPointF(u, v)};
        }
        return g;
    };
    auto toJson = [xywh, integers](const Geometry& g) {
        if (g.points.size() < 2) return json::array();
        const QPointF a = g.points[0], b = g.points[1];
        double x0 = std::min(a.x(), b.x()), y0 = std::min(a.y(), b.y()), x1 = std::max(a.x(), b.x()), y1 = std::max(a.y(), b.y());
        if (integers) {
            x0 = std::round(x0), y0 = std::round(y0), x1 = std::max(x0 + 1, std::round(x1)), y1 = std::max(y0 + 1, std::round(y1));
            return xywh ? json{std::int64_t(x0), std::int64_t(y0), std::int64_t(x1 - x0), std::int64_t(y1 - y0)}
                        : json{std::int64_t(x0), std::int64_t(y0), std::int64_t(x1), std::int64_t(y1)};
        }
        return xywh ? json{round3(x0), round3(y0), round3(x1 - x0), round3(y1 - y0)} : json{round3(x0), round3(y0), round3(x1), round3(y1)};
    };
    k.setGeometry = [rectKey, toJson](json& item, const Geometry& g, double) {
        if (rectKey.empty()) item = toJson(g);
        else item[rectKey] = toJson(g);
    };
    k.create = [rectKey, toJson](const Gesture& g, double) {
        Geometry r;
        r.shape = Shape::Rect;
        r.points = g.points;
        return rectKey.empty() ? toJson(r) : json{{rectKey, toJson(r)}};
    };
    return k;
}

namespace {
/// The item's keys as a Shape track (keys without the point count of the first are skipped).
ShapeTrack shapeTrack(const json& item, const std::string& keysKey, const std::string& timeKey, const std::string& pointsKey,
                      const std::string& interpKey) {
    ShapeTrack t;
    if (!item.is_object() || !item.contains(keysKey) || !item[keysKey].is_array()) return t;
    for (const json& key : item[keysKey]) {
        if (!key.is_object() || !key.contains(timeKey) || !key[timeKey].is_number()) continue;
        tl::Shape s;
        for (const QPointF& p : pointsFromJson(key.value(pointsKey, json::array()))) s.emplace_back(float(p.x()), float(p.y()));
        Interp in = Interp::Linear;
        if (!interpKey.empty() && key.contains(interpKey) && key[interpKey].is_string())
            in = interpFromName(key[interpKey].get<std::string>()).value_or(Interp::Linear);
        if (!s.empty() && t.accepts(s)) t.setKey(key[timeKey].get<double>(), std::move(s), in);
    }
    return t;
}
}  // namespace

ItemKind keyedShapeKind(QString id, QString title, std::string pointer, Shape shape, std::string keysKey,
                        std::string timeKey, std::string pointsKey, std::string interpKey) {
    ItemKind k;
    k.id = std::move(id);
    k.title = std::move(title);
    k.pointer = std::move(pointer);
    k.keyed = KeyedProperty{"Shape", keysKey, timeKey, interpKey};
    k.geometry = [=](const json& item, double frame) {
        Geometry g;
        g.shape = shape;
        for (const glm::vec2& p : shapeTrack(item, keysKey, timeKey, pointsKey, interpKey).evaluate(frame)) g.points.emplace_back(p.x, p.y);
        return g;
    };
    k.setGeometry = [=](json& item, const Geometry& g, double frame) {
        if (!item.is_object()) item = json::object();
        json& keys = item[keysKey];
        if (!keys.is_array()) keys = json::array();
        // The key at this frame, or a new one in time order.
        std::size_t i = 0;
        while (i < keys.size() && keys[i].is_object() && keys[i].value(timeKey, 0.0) < frame) ++i;
        if (i < keys.size() && keys[i].is_object() && keys[i].value(timeKey, 0.0) == frame) {
            keys[i][pointsKey] = pointsToJson(g.points);
            return;
        }
        json key = {{timeKey, timeJson(frame)}, {pointsKey, pointsToJson(g.points)}};
        if (!interpKey.empty()) key[interpKey] = i > 0 && keys[i - 1].is_object() ? keys[i - 1].value(interpKey, "linear") : "linear";
        keys.insert(keys.begin() + std::ptrdiff_t(i), std::move(key));
    };
    k.create = [=](const Gesture& g, double frame) {
        json key = {{timeKey, timeJson(frame)}, {pointsKey, pointsToJson(g.points)}};
        if (!interpKey.empty()) key[interpKey] = "linear";
        return json{{keysKey, json::array({key})}};
    };
    return k;
}

QColor itemColour(const ItemKind& k, const json& item, int kindIndex) {
    if (k.colour) return k.colour(item);
    static const QColor palette[] = {QColor(255, 196, 64), QColor(90, 200, 255), QColor(255, 110, 150),
                                     QColor(130, 230, 120), QColor(200, 150, 255), QColor(255, 150, 80)};
    return palette[std::abs(kindIndex) % 6];
}

std::vector<double> keyTimes(const ItemKind& k, const json& item) {
    std::vector<double> out;
    if (!k.keyed || !item.is_object() || !item.contains(k.keyed->keysKey) || !item[k.keyed->keysKey].is_array()) return out;
    for (const json& key : item[k.keyed->keysKey])
        if (key.is_object() && key.contains(k.keyed->timeKey) && key[k.keyed->timeKey].is_number())
            out.push_back(key[k.keyed->timeKey].get<double>());
    return out;
}

}  // namespace tl::app::editing
