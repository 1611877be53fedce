#include "app/editing/tool_options.h"

#include <QCheckBox>
#include <QColorDialog>
#include <QComboBox>
#include <QSignalBlocker>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>

#include <algorithm>
#include <cmath>

#include "app/editing/edit_session.h"
#include "app/editing/viewport_tools.h"
#include "core/color/transfer.h"

namespace tl::app::editing {

using nlohmann::json;

namespace {

double number(const json& v, double fallback) { return v.is_number() ? v.get<double>() : fallback; }

/// A linear [r, g, b] colour as the swatch shows it (sRGB-encoded, its brightest channel at 1).
QColor swatchOf(const json& rgb) {
    double peak = 0;
    for (int c = 0; c < 3; ++c) peak = std::max(peak, rgb.is_array() && rgb.size() == 3 ? number(rgb[c], 0) : 0.0);
    auto channel = [&](int c) {
        const double x = peak > 0 ? number(rgb[c], 0) / peak : 1.0;
        return int(std::lround(std::clamp(linearToSrgb(float(x)), 0.f, 1.f) * 255));
    };
    return QColor(channel(0), channel(1), channel(2));
}

}  // namespace

ToolOptionsBar::ToolOptionsBar(ViewportTools* tools, QWidget* parent) : QWidget(parent), m_tools(tools) {
    m_layout = new QHBoxLayout(this);
    m_layout->setContentsMargins(6, 0, 6, 0);
    m_layout->setSpacing(4);
    connect(tools, &ViewportTools::toolChanged, this, &ToolOptionsBar::rebuild);
    // A choice stepped by its key shows its new value (the other editors set their own).
    connect(tools, &ViewportTools::optionsChanged, this, [this] {
        const json values = m_tools->options();
        for (QComboBox* box : findChildren<QComboBox*>()) {
            const std::string key = box->objectName().mid(7).toStdString();  // "option-..."
            const int i = box->findData(QString::fromStdString(values.value(key, json()).dump()));
            if (i >= 0 && i != box->currentIndex()) {
                QSignalBlocker quiet(box);
                box->setCurrentIndex(i);
            }
        }
    });
    rebuild();
}

void ToolOptionsBar::rebuild() {
    while (QLayoutItem* item = m_layout->takeAt(0)) {
        delete item->widget();
        delete item;
    }
    const EditorSpec* spec = m_tools->session()->spec();
    const ToolBinding* b = spec ? m_tools->activeBinding() : nullptr;
    const json values = m_tools->options();
    // Empty for a tool without options (a tool bar's widget is not hidden by hide()).
    if (!b || !b->options.is_array() || b->options.empty()) return;
    for (const json& f : b->options) {
        const std::string key = f.value("key", "");
        const QString label = QString::fromStdString(f.value("label", key));
        const QString tip = QString::fromStdString(f.value("description", ""));
        const std::string kind = f.value("kind", "number");
        const json v = values.value(key, json());
        QWidget* editor = nullptr;
        if (kind == "bool") {
            auto* box = new QCheckBox(label);
            box->setChecked(v.is_boolean() && v.get<bool>());
            connect(box, &QCheckBox::toggled, this, [this, key](bool on) { m_tools->setOption(key, on); });
            editor = box;
        } else if (kind == "choice") {
            m_layout->addWidget(new QLabel(label));
            auto* box = new QComboBox;
            for (const json& c : f.value("values", json::array()))
                box->addItem(QString::fromStdString(c.value("label", "")), QString::fromStdString(c.value("value", json()).dump()));
            box->setCurrentIndex(std::max(0, box->findData(QString::fromStdString(v.dump()))));
            connect(box, &QComboBox::currentIndexChanged, this, [this, key, box](int) {
                m_tools->setOption(key, json::parse(box->currentData().toString().toStdString()));
            });
            editor = box;
        } else if (kind == "color") {
            m_layout->addWidget(new QLabel(label));
            auto* swatch = new QPushButton;
            swatch->setStyleSheet(QString("background: %1; min-width: 28px;").arg(swatchOf(v).name()));
            connect(swatch, &QPushButton::clicked, this, [this, key, swatch] {
                const QColor c = QColorDialog::getColor(swatchOf(m_tools->options().value(key, json())), this, "Colour");
                if (!c.isValid()) return;
                const json rgb = {srgbToLinear(float(c.redF())), srgbToLinear(float(c.greenF())), srgbToLinear(float(c.blueF()))};
                m_tools->setOption(key, rgb);
                swatch->setStyleSheet(QString("background: %1; min-width: 28px;").arg(swatchOf(rgb).name()));
            });
            editor = swatch;
        } else {
            m_layout->addWidget(new QLabel(label));
            auto* box = new QDoubleSpinBox;
            box->setRange(number(f.value("min", json()), 0), number(f.value("max", json()), 1e6));
            box->setDecimals(f.value("decimals", 2));
            box->setSingleStep(number(f.value("step", json()), 0.1));
            box->setValue(number(v, 0));
            box->setMaximumWidth(80);
            connect(box, &QDoubleSpinBox::valueChanged, this, [this, key](double x) { m_tools->setOption(key, x); });
            editor = box;
        }
        editor->setObjectName(QString::fromStdString("option-" + key));
        editor->setToolTip(tip);
        m_layout->addWidget(editor);
    }
    m_layout->addStretch(1);
    // Widgets added to a bar already on screen stay hidden until shown.
    for (QWidget* w : findChildren<QWidget*>(Qt::FindDirectChildrenOnly)) w->show();
}

}  // namespace tl::app::editing
