#include "app/editing/inspector.h"

#include <QApplication>
#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QSlider>
#include <QSpinBox>
#include <QTimer>
#include <QVBoxLayout>

#include <cmath>
#include <limits>
#include <optional>

#include "app/commands/set_field.h"
#include "app/editing/bar_graph_editor.h"
#include "app/editing/curve_editor.h"
#include "app/editing/edit_session.h"
#include "app/project.h"
#include "core/color/transfer.h"
#include "core/document/mode_registry.h"
#include "core/document/schema.h"

namespace tl::app::editing {

using nlohmann::json;

namespace {
QString title(const std::string& key) {
    QString t = QString::fromStdString(key).replace('_', ' ');
    if (!t.isEmpty()) t[0] = t[0].toUpper();
    return t;
}

QString tooltipOf(const json& f) {
    QString t = QString::fromStdString(f.value("description", ""));
    if (f.contains("min") && f.contains("max"))
        t += QString("\nRange %1 … %2").arg(f["min"].get<double>(), 0, 'g', 7).arg(f["max"].get<double>(), 0, 'g', 7);
    if (f.contains("default") && !f["default"].is_null() && !f["default"].is_object() && !f["default"].is_array())
        t += "\nDefault " + QString::fromStdString(f["default"].dump());
    return t.trimmed();
}

bool isColourKey(const std::string& key) { return key.find("color") != std::string::npos || key.find("colour") != std::string::npos; }

/// A spin box that never takes the wheel unless it has the focus: scrolling the panel must not edit.
template <class Box>
Box* quietBox() {
    auto* b = new Box;
    b->setFocusPolicy(Qt::StrongFocus);
    b->setMinimumWidth(60);
    b->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
    return b;
}

/// An [r, g, b] linear colour's HDR intensity: its largest component.
double intensityOf(const json& rgb) {
    double i = 0.0;
    if (rgb.is_array())
        for (const json& x : rgb)
            if (x.is_number()) i = std::max(i, x.get<double>());
    return i;
}

/// The colour's hue at intensity 1, sRGB-encoded for a swatch.
QColor hueOf(const json& rgb) {
    const double i = intensityOf(rgb);
    auto channel = [&](std::size_t c) {
        const double x = rgb.is_array() && rgb.size() > c && rgb[c].is_number() && i > 0 ? rgb[c].get<double>() / i : 0.0;
        return int(std::lround(std::clamp(linearToSrgb(float(x)), 0.f, 1.f) * 255));
    };
    return QColor(channel(0), channel(1), channel(2));
}

/// A list of numbers as the text fields show it: "1, 0.5, 0.25".
QString numbersText(const json& list) {
    QStringList parts;
    if (list.is_array())
        for (const json& x : list)
            if (x.is_number()) parts << QString::number(x.get<double>(), 'g', 7);
    return parts.join(", ");
}

/// Where a value lies on a slider of 0…1000 over [lo, hi].
int sliderPosition(double x, double lo, double hi) { return int(std::lround((x - lo) / std::max(1e-300, hi - lo) * 1000)); }

double finiteOr(const json& f, const char* key, double fallback) {
    return f.contains(key) && f[key].is_number() ? f[key].get<double>() : fallback;
}
}  // namespace

Inspector::Inspector(Project* project, EditSession* session, QWidget* parent)
    : QWidget(parent), m_project(project), m_session(session) {
    m_layout = new QVBoxLayout(this);
    m_layout->setContentsMargins(8, 8, 8, 8);
    const ModeInfo* mode = findMode(project->mode().toStdString());
    m_schema = mode && mode->schema ? mode->schema() : schemaFromJson(project->root());
    connect(project, &Project::changed, this, [this](const QString& pointer) {
        if (!m_pushing && !refreshInPlace(pointer.toStdString())) scheduleRebuild();
    });
    if (session) connect(session, &EditSession::selectionChanged, this, &Inspector::scheduleRebuild);
    rebuild();
}

QWidget* Inspector::editorFor(const std::string& pointer) const {
    auto it = m_editors.find(pointer);
    return it == m_editors.end() ? nullptr : it->second;
}

bool Inspector::refreshInPlace(const std::string& pointer) {
    // A value edited from outside (undo, redo) of a field shown with a plain widget is updated
    // where it is, so a widget the user holds stays; anything else rebuilds the panel.
    auto it = m_editors.find(pointer);
    if (it == m_editors.end()) return false;
    QWidget* w = it->second;
    const json v = m_project->value(pointer);
    if (auto* box = m_editors.count(pointer + "#box") ? m_editors[pointer + "#box"] : nullptr) w = box;
    const QSignalBlocker block(w);
    if (auto* c = qobject_cast<QCheckBox*>(w); c && v.is_boolean()) c->setChecked(v.get<bool>());
    else if (auto* s = qobject_cast<QSpinBox*>(w); s && v.is_number_integer()) s->setValue(v.get<int>());
    else if (auto* d = qobject_cast<QDoubleSpinBox*>(w); d && v.is_number()) {
        d->setValue(v.get<double>());
        if (auto* slider = it->second->findChild<QSlider*>("slider")) {
            const QSignalBlocker b(slider);
            slider->setValue(sliderPosition(d->value(), d->minimum(), d->maximum()));
        }
    } else if (auto* bars = qobject_cast<BarGraphEditor*>(w); bars && v.is_array() && !v.empty()) {
        std::vector<float> values;
        for (const json& x : v) values.push_back(x.is_number() ? x.get<float>() : 0.0f);
        bars->setValues(values);
    } else if (auto* curve = qobject_cast<CurveEditor*>(w)) {
        curve->setKeys(trackKeys(pointer));
    } else if (auto* e = qobject_cast<QLineEdit*>(w); e && (v.is_string() || v.is_array())) {
        e->setText(v.is_string() ? QString::fromStdString(v.get<std::string>()) : numbersText(v));
        e->setStyleSheet("");
    } else return false;
    return true;
}

void Inspector::scheduleRebuild() {
    // Later, not now: the change may come from one of the widgets this would delete.
    if (m_rebuildQueued) return;
    m_rebuildQueued = true;
    QTimer::singleShot(0, this, [this] {
        m_rebuildQueued = false;
        // Not under an open menu or popup (a widget of this panel may own it): once it closes.
        if (QApplication::activePopupWidget()) {
            QTimer::singleShot(50, this, [this] { scheduleRebuild(); });
            return;
        }
        rebuild();
    });
}

json Inspector::valueOr(const std::string& pointer, const json& field) const {
    json v = m_project->value(pointer);
    return v.is_null() ? field.value("default", json()) : v;
}

void Inspector::rebuild() {
    m_editors.clear();
    if (m_body) {
        m_body->hide();
        m_body->deleteLater();
    }
    m_body = new QWidget;
    auto* column = new QVBoxLayout(m_body);
    column->setContentsMargins(0, 0, 0, 0);
    m_base.clear();
    json fields = m_schema;
    std::optional<std::string> fieldPrefix;  // the pointer the listed fields' keys are under (default m_base)
    QString heading = QString("<b>%1</b> document").arg(m_project->mode());
    if (m_session && m_session->selection().size() == 1) {
        const ItemRef r = m_session->selection().front();
        if (const ItemKind* k = m_session->kind(r.kind)) {
            m_base = itemPointer(*k, r.index, r.parent);
            fields = schemaFieldsAt(m_schema, m_base);
            if (fields.is_null()) {
                // An item that is one value (a rectangle at "/rect"): that field alone.
                const json field = schemaFieldAt(m_schema, m_base);
                if (field.is_object()) {
                    fieldPrefix = m_base.substr(0, m_base.rfind('/'));
                    fields = json::array({field});
                } else {
                    fields = schemaFromJson(m_session->item(r));
                }
            }
            heading = "<b>" + m_session->name(r).toHtmlEscaped() + "</b>";
            const int point = m_session->selectedPoint();
            const std::string pointPointer = m_base + "/" + k->pointObjectsKey + "/" + std::to_string(point);
            if (!k->pointObjectsKey.empty() && point >= 0 && m_project->value(pointPointer).is_object()) {
                // A selected control point: its own fields (colour, intensity... between points
                // the engine interpolates them).
                const json pointFields = schemaFieldsAt(m_schema, pointPointer);
                if (pointFields.is_array()) {
                    m_base = pointPointer;
                    fields = pointFields;
                    heading += QString(" · point %1").arg(point + 1);
                }
            }
        }
    } else if (m_session && m_session->selection().size() > 1) {
        heading = QString("<b>%1 items</b> selected").arg(m_session->selection().size());
        fields = json::array();
    }
    auto* label = new QLabel(heading);
    label->setWordWrap(true);
    column->addWidget(label);
    // The mode's actions on the selected item (light painting: animate a light along a stroke).
    if (m_session && m_session->selection().size() == 1 && m_session->spec()) {
        const ItemRef r = m_session->selection().front();
        for (const ItemAction& a : m_session->spec()->itemActions) {
            if (a.kind != r.kind || (!a.apply && !a.job)) continue;
            const LoadedDocument doc = m_project->loaded();
            auto* button = new QPushButton(a.label ? a.label(r, doc) : QString());
            button->setObjectName("action-" + a.id);
            button->setToolTip(a.tip);
            if (a.job) {
                // Work on the page's worker: the page runs it (progress bar, Cancel).
                connect(button, &QPushButton::clicked, this, [this, r, id = a.id] { emit jobRequested(id, r); });
                column->addWidget(button);
                continue;
            }
            connect(button, &QPushButton::clicked, this, [this, r, apply = a.apply, button] {
                auto edit = apply(r, m_project->loaded());
                if (!edit) {
                    button->setToolTip(QString::fromStdString(edit.error().message));
                    return;
                }
                m_session->apply(*edit);
            });
            column->addWidget(button);
        }
        for (const ItemPanel& panel : m_session->spec()->itemPanels)
            if (panel.kind == r.kind && panel.make)
                if (QWidget* w = panel.make(m_session, r, m_project->loaded())) column->addWidget(w);
    }
    auto* form = new QFormLayout;
    form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    form->setRowWrapPolicy(QFormLayout::WrapLongRows);
    column->addLayout(form);
    if (fields.is_array()) addFields(form, fieldPrefix.value_or(m_base), fields, 0);
    column->addStretch(1);
    m_layout->addWidget(m_body);
}

void Inspector::addFields(QFormLayout* form, const std::string& prefix, const json& fields, int depth) {
    for (const json& f : fields) {
        const std::string key = f.value("key", "");
        if (prefix.empty() && (key == "timelight" || key == "mode")) continue;
        const std::string pointer = prefix + "/" + key;
        const std::string kind = f.value("kind", "value");
        if (kind == "object" && f.contains("fields") && !(f.value("optional", false) && m_project->value(pointer).is_null())) {
            auto* box = new QGroupBox(title(key));
            box->setToolTip(tooltipOf(f));
            auto* inner = new QFormLayout(box);
            inner->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
            inner->setRowWrapPolicy(QFormLayout::WrapLongRows);
            addFields(inner, pointer, f["fields"], depth + 1);
            form->addRow(box);
            continue;
        }
        QWidget* e = makeEditor(pointer, f);
        if (!e) continue;
        e->setToolTip(tooltipOf(f));
        e->setObjectName(QString::fromStdString("field:" + pointer));  // found by the field's pointer
        m_editors[pointer] = e;
        auto* name = new QLabel(title(key));
        name->setToolTip(tooltipOf(f));
        name->setWordWrap(true);
        form->addRow(name, e);
    }
}

QWidget* Inspector::makeEditor(const std::string& pointer, const json& f) {
    const std::string kind = f.value("kind", "value");
    const json v = valueOr(pointer, f);
    auto gesture = std::make_shared<int>(newGestureId());
    if (kind == "bool") {
        auto* c = new QCheckBox;
        c->setChecked(v.is_boolean() && v.get<bool>());
        connect(c, &QCheckBox::toggled, this, [this, pointer](bool on) { push(pointer, on, 0); });
        return c;
    }
    if (kind == "int" && !f.value("optional", false)) {
        auto* s = quietBox<QSpinBox>();
        s->setRange(int(std::max(finiteOr(f, "min", -1e9), -1e9)), int(std::min(finiteOr(f, "max", 1e9), 1e9)));
        s->setValue(v.is_number() ? v.get<int>() : 0);
        s->setAccelerated(true);
        connect(s, &QSpinBox::valueChanged, this, [this, pointer, gesture](int x) { push(pointer, x, *gesture); });
        connect(s, &QSpinBox::editingFinished, this, [gesture] { *gesture = newGestureId(); });
        return s;
    }
    if (kind == "number" && !f.value("optional", false)) {
        const double lo = finiteOr(f, "min", -1e9), hi = finiteOr(f, "max", 1e9);
        auto* s = quietBox<QDoubleSpinBox>();
        s->setRange(lo, hi);
        s->setDecimals(4);
        s->setSingleStep(hi - lo <= 10 ? 0.01 : hi - lo <= 1000 ? 0.1 : 1.0);
        s->setValue(v.is_number() ? v.get<double>() : 0.0);
        connect(s, &QDoubleSpinBox::valueChanged, this, [this, pointer, gesture](double x) { push(pointer, x, *gesture); });
        connect(s, &QDoubleSpinBox::editingFinished, this, [gesture] { *gesture = newGestureId(); });
        if (hi - lo > 1e5) return s;
        // A bounded number gets a slider beside its box; one drag is one undo step.
        auto* row = new QWidget;
        auto* h = new QHBoxLayout(row);
        h->setContentsMargins(0, 0, 0, 0);
        auto* slider = new QSlider(Qt::Horizontal);
        slider->setObjectName("slider");
        slider->setRange(0, 1000);
        slider->setPageStep(100);  // Page Up / Down: a tenth of the range; the arrows a thousandth
        slider->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
        slider->setMinimumWidth(40);
        slider->setValue(sliderPosition(s->value(), lo, hi));
        connect(slider, &QSlider::valueChanged, s, [s, lo, hi](int p) { s->setValue(lo + (hi - lo) * p / 1000.0); });
        connect(s, &QDoubleSpinBox::valueChanged, slider, [slider, lo, hi](double x) {
            const QSignalBlocker b(slider);
            slider->setValue(sliderPosition(x, lo, hi));
        });
        connect(slider, &QSlider::sliderReleased, this, [gesture] { *gesture = newGestureId(); });
        h->addWidget(slider, 2);
        h->addWidget(s, 1);
        m_editors[pointer + "#box"] = s;
        return row;
    }
    if (kind == "choice" || kind == "color_space") {
        auto* c = new QComboBox;
        c->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
        c->setMinimumWidth(60);
        QStringList items;
        if (kind == "choice")
            for (const json& n : f["choices"]) items << QString::fromStdString(n.get<std::string>());
        else
            items = {"srgb", "rec709", "linear", "gamma2.2"};
        c->addItems(items);
        if (kind == "color_space") {
            c->setEditable(true);
            c->lineEdit()->setPlaceholderText("by the file's type");  // an optional tag's default
        }
        c->setCurrentText(v.is_string() ? QString::fromStdString(v.get<std::string>()) : QString());
        connect(c, &QComboBox::textActivated, this, [this, pointer](const QString& t) { push(pointer, t.toStdString(), 0); });
        return c;
    }
    if (kind == "numbers" && isColourKey(f.value("key", "")) && v.is_array() && v.size() == 3) {
        // A linear colour: the swatch shows its hue at intensity 1, the box its HDR intensity
        // (the largest component), so a colour of 4, 2, 1 is orange at intensity 4.
        auto* row = new QWidget;
        auto* h = new QHBoxLayout(row);
        h->setContentsMargins(0, 0, 0, 0);
        auto* swatchButton = new QPushButton;
        swatchButton->setObjectName("colourSwatch");
        auto paintSwatch = [swatchButton](const json& rgb) {
            swatchButton->setStyleSheet(QString("background: %1; min-width: 36px;").arg(hueOf(rgb).name()));
        };
        paintSwatch(v);
        auto* box = quietBox<QDoubleSpinBox>();
        box->setObjectName("intensity");
        box->setRange(0, 100000);
        box->setDecimals(3);
        box->setValue(intensityOf(v));
        box->setToolTip("Intensity (the largest linear component)");
        // Both read the colour as it is now: a hue picked keeps the intensity, and the reverse.
        connect(swatchButton, &QPushButton::clicked, this, [this, pointer, box, paintSwatch] {
            const QColor c = QColorDialog::getColor(hueOf(m_project->value(pointer)), this, "Colour");
            if (!c.isValid()) return;
            const double i = std::max(box->value(), 1e-6);
            const json after = {srgbToLinear(float(c.redF())) * i, srgbToLinear(float(c.greenF())) * i, srgbToLinear(float(c.blueF())) * i};
            push(pointer, after, 0);
            paintSwatch(after);
        });
        connect(box, &QDoubleSpinBox::valueChanged, this, [this, pointer, gesture](double i) {
            const json cur = m_project->value(pointer);
            const double now = intensityOf(cur);
            json after = json{i, i, i};
            if (now > 0 && cur.is_array() && cur.size() == 3)
                after = {cur[0].get<double>() * i / now, cur[1].get<double>() * i / now, cur[2].get<double>() * i / now};
            push(pointer, after, *gesture);
        });
        connect(box, &QDoubleSpinBox::editingFinished, this, [gesture] { *gesture = newGestureId(); });
        h->addWidget(swatchButton);
        h->addWidget(box, 1);
        return row;
    }
    if (kind == "numbers" && finiteOr(f, "min", -1) == 0.0 && finiteOr(f, "max", 0) == 1.0 && v.is_array() && !v.empty()) {
        // Values in [0, 1], one per frame of a window (shutter weights): a bar graph, painted
        // across in one drag (one undo step).
        auto* bars = new BarGraphEditor;
        bars->setPresetKind("weights");
        std::vector<float> values;
        for (const json& x : v) values.push_back(x.is_number() ? x.get<float>() : 0.0f);
        bars->setValues(values);
        if (m_session && m_session->spec() && m_session->spec()->valuesPresets) {
            const auto presets = m_session->spec()->valuesPresets;
            bars->setPresetProvider([presets](int n) {
                std::vector<BarPreset> out;
                for (const ValuesPreset& p : presets(n)) out.push_back({p.label, p.description, p.values});
                return out;
            });
        }
        connect(bars, &BarGraphEditor::valuesEdited, this, [this, pointer, gesture](const std::vector<float>& w) {
            json after = json::array();
            for (float x : w) after.push_back(std::round(double(x) * 1e6) / 1e6);
            push(pointer, after, *gesture);
        });
        connect(bars, &BarGraphEditor::gestureFinished, this, [gesture] { *gesture = newGestureId(); });
        connect(bars, &BarGraphEditor::gestureCancelled, this, [gesture] { *gesture = newGestureId(); });
        return bars;
    }
    if (kind == "numbers" && v.is_array() && (v.size() == 2 || v.size() == 4) &&
        std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_number(); })) {
        // A point (x, y) or a rectangle (x0, y0, x1, y1): one box per coordinate.
        auto* row = new QWidget;
        auto* h = new QHBoxLayout(row);
        h->setContentsMargins(0, 0, 0, 0);
        static const char* names2[] = {"x", "y"};
        static const char* names4[] = {"x0", "y0", "x1", "y1"};
        for (std::size_t i = 0; i < v.size(); ++i) {
            auto* s = quietBox<QDoubleSpinBox>();
            s->setRange(std::max(finiteOr(f, "min", -1e6), -1e6), std::min(finiteOr(f, "max", 1e6), 1e6));
            // Whole-pixel values show no decimals, so four boxes fit the column.
            const bool whole = std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_number_integer(); });
            s->setDecimals(whole ? 0 : 2);
            s->setPrefix(QString(v.size() == 2 ? names2[i] : names4[i]) + " ");
            s->setValue(v[i].get<double>());
            connect(s, &QDoubleSpinBox::valueChanged, this, [this, pointer, i, gesture](double x) {
                json after = m_project->value(pointer);
                if (!after.is_array() || after.size() <= i) return;
                after[i] = x;
                push(pointer, after, *gesture);
            });
            connect(s, &QDoubleSpinBox::editingFinished, this, [gesture] { *gesture = newGestureId(); });
            h->addWidget(s);
        }
        return row;
    }
    if (kind == "string" || kind == "numbers" || kind == "int" || kind == "number") {
        // Text, a list of numbers, or an optional number (empty: the default).
        auto* e = new QLineEdit;
        e->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
        e->setMinimumWidth(60);
        const bool list = kind == "numbers";
        const bool number = kind == "int" || kind == "number";
        QString text;
        if (list && v.is_array()) {
            text = numbersText(v);
        } else if (v.is_string()) {
            text = QString::fromStdString(v.get<std::string>());
        } else if (v.is_number()) {
            text = QString::number(v.get<double>(), 'g', 10);
        }
        e->setText(text);
        if (number) e->setPlaceholderText("default");
        connect(e, &QLineEdit::editingFinished, this, [this, e, pointer, list, number, kind] {
            const QString t = e->text().trimmed();
            json after;
            auto bad = [e](const QString& why) {
                e->setStyleSheet("border: 1px solid #d05050;");
                e->setToolTip(why);
            };
            if (list) {
                after = json::array();
                for (const QString& part : t.split(',', Qt::SkipEmptyParts)) {
                    bool ok = false;
                    const double d = part.trimmed().toDouble(&ok);
                    if (!ok) return bad("'" + part.trimmed() + "' is not a number");
                    after.push_back(d);
                }
            } else if (number) {
                if (!t.isEmpty()) {
                    bool ok = false;
                    const double d = t.toDouble(&ok);
                    if (!ok || (kind == "int" && d != std::floor(d))) return bad("'" + t + "' is not a " + (kind == "int" ? "whole " : "") + "number");
                    after = kind == "int" ? json(std::int64_t(d)) : json(d);
                }
            } else {
                after = t.toStdString();
            }
            e->setStyleSheet("");
            if (after != m_project->value(pointer)) push(pointer, after, 0);
        });
        return e;
    }
    if (kind == "track") {
        // An animated number: its keys in the curve editor, one undo step per gesture.
        auto* curve = new CurveEditor;
        curve->setMinimumHeight(200);
        curve->setKeys(trackKeys(pointer));
        if (f.contains("min") && f.contains("max") && f["min"].is_number() && f["max"].is_number())
            curve->setValueRange(f["min"].get<double>(), f["max"].get<double>());
        // A track of an object with a frame count (an animation's progress) spans its frames.
        const json frames = m_project->value(pointer.substr(0, pointer.rfind('/')) + "/frames");
        if (frames.is_number_integer() && frames.get<int>() > 1) curve->setFrameRange(0, frames.get<int>() - 1);
        curve->fitView();
        connect(curve, &CurveEditor::keysEdited, this, [this, pointer, gesture](const std::vector<tl::Key<float>>& keys) {
            FloatTrack t;
            for (const auto& k : keys) t.setKey(k.time, k.value, k.interp);
            push(pointer, trackToJson(t), *gesture);
        });
        connect(curve, &CurveEditor::gestureFinished, this, [gesture] { *gesture = newGestureId(); });
        return curve;
    }
    // Lists and shapes are the canvas's and the outliner's: say what there is.
    const json cur = m_project->value(pointer);
    QString what = kind == "track" ? (cur.is_object() ? QString("%1 keys").arg(cur.value("keys", json::array()).size()) : "no keys")
                   : cur.is_array() ? QString("%1 item%2").arg(cur.size()).arg(cur.size() == 1 ? "" : "s")
                   : cur.is_null()  ? QString("none")
                                    : QString::fromStdString(cur.dump()).left(40);
    auto* l = new QLabel(what);
    l->setObjectName("summary");
    return l;
}

std::vector<tl::Key<float>> Inspector::trackKeys(const std::string& pointer) const {
    const json cur = m_project->value(pointer);
    if (!cur.is_null())
        if (auto t = trackFromJson<float>(cur, pointer)) return t->keys();
    // No track yet: what the engines read then, a linear 0 → 1 over the frames (when there are).
    const json frames = m_project->value(pointer.substr(0, pointer.rfind('/')) + "/frames");
    const int last = frames.is_number_integer() ? std::max(1, frames.get<int>() - 1) : 100;
    return {{0.0, 0.0f, Interp::Linear}, {double(last), 1.0f, Interp::Linear}};
}

void Inspector::push(const std::string& pointer, const json& after, int gesture) {
    m_pushing = true;
    m_project->undoStack()->push(new SetFieldCommand(m_project, pointer, m_project->value(pointer), after, gesture));
    m_pushing = false;
}

}  // namespace tl::app::editing
