//! Any rubsim HDF5 file read back whole, as a tree of groups, float and string
//! datasets (each with its `units`) and string attributes: what the Python package
//! returns, so its results are the file's numbers, bit for bit. Every dataset rubsim
//! writes is `f64` or a variable-length UTF-8 string and every attribute a scalar
//! string (the writers of [`crate::h5`]); anything else is refused by name.

use std::path::Path;

use hdf5::types::VarLenUnicode;

use crate::h5::map_error;
use crate::IoError;

/// The values of one dataset.
#[derive(Debug, Clone, PartialEq)]
pub enum TreeData {
    /// A float array of `shape`, row-major.
    Floats {
        /// Dimensions (empty for a scalar).
        shape: Vec<usize>,
        /// Values, row-major.
        values: Vec<f64>,
    },
    /// A 1-D array of labels.
    Strings(Vec<String>),
}

/// One dataset: its name in its group, its `units` attribute, its other attributes
/// and its values.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeDataset {
    /// Name within the parent group.
    pub name: String,
    /// The `units` attribute (`rad/s`, `1`, …; empty if absent).
    pub units: String,
    /// Attributes other than `units`.
    pub attrs: Vec<(String, String)>,
    /// Values.
    pub data: TreeData,
}

/// One group: its attributes, datasets and sub-groups, each list in name order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TreeGroup {
    /// String attributes.
    pub attrs: Vec<(String, String)>,
    /// Datasets.
    pub datasets: Vec<TreeDataset>,
    /// Sub-groups by name.
    pub groups: Vec<(String, TreeGroup)>,
}

fn attrs(location: &hdf5::Location, skip: &str) -> hdf5::Result<Vec<(String, String)>> {
    let mut names = location.attr_names()?;
    names.sort();
    names
        .into_iter()
        .filter(|name| name != skip)
        .map(|name| {
            let attr = location.attr(&name)?;
            if !attr.dtype()?.is::<VarLenUnicode>() {
                return Err(hdf5::Error::from(format!(
                    "attribute {name}: not a string (rubsim writes only string attributes)"
                )));
            }
            let value: VarLenUnicode = attr.read_scalar()?;
            Ok((name, value.as_str().to_string()))
        })
        .collect()
}

fn read_group(group: &hdf5::Group) -> hdf5::Result<TreeGroup> {
    let mut tree = TreeGroup {
        attrs: attrs(group, "")?,
        ..TreeGroup::default()
    };
    let mut names = group.member_names()?;
    names.sort();
    for name in names {
        if let Ok(child) = group.group(&name) {
            tree.groups.push((name, read_group(&child)?));
            continue;
        }
        let dataset = group.dataset(&name)?;
        let dtype = dataset.dtype()?;
        let data = if dtype.is::<f64>() {
            TreeData::Floats {
                shape: dataset.shape(),
                values: dataset.read_raw::<f64>()?,
            }
        } else if dtype.is::<VarLenUnicode>() {
            TreeData::Strings(
                dataset
                    .read_raw::<VarLenUnicode>()?
                    .iter()
                    .map(|v| v.as_str().to_string())
                    .collect(),
            )
        } else {
            return Err(hdf5::Error::from(format!(
                "dataset {name}: neither f64 nor a string (not written by rubsim)"
            )));
        };
        let units = if dataset.attr_names()?.iter().any(|a| a == "units") {
            let value: VarLenUnicode = dataset.attr("units")?.read_scalar()?;
            value.as_str().to_string()
        } else {
            String::new()
        };
        tree.datasets.push(TreeDataset {
            name,
            units,
            attrs: attrs(&dataset, "units")?,
            data,
        });
    }
    Ok(tree)
}

/// Reads the whole file at `path`.
pub fn read_tree(path: &Path) -> Result<TreeGroup, IoError> {
    let map = map_error(path);
    crate::seal::verify(path)?;
    let file = hdf5::File::open(path).map_err(&map)?;
    read_group(&file).map_err(&map)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file written by the crate's own writers reads back exactly: floats bit for bit,
    /// shapes, units, labels and attributes.
    #[test]
    fn reads_back_what_the_writers_wrote() {
        let dir = std::env::temp_dir().join(format!("rub-io-tree-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("tree.h5");
        let values = [0.1, -2.5e-300, f64::NAN, 1.0 / 3.0, 7.0, 8.0];
        {
            let file = hdf5::File::create(&path).unwrap();
            crate::h5::write_string_attr(&file, "command", "modes").unwrap();
            let group = file.create_group("modes").unwrap();
            crate::h5::write_matrix(&group, "m", 2, 3, &values, "rad/s").unwrap();
            crate::h5::write_strings(&group, "names", &["a".into(), "b c".into()]).unwrap();
        }
        let tree = read_tree(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(
            tree.attrs,
            vec![("command".to_string(), "modes".to_string())]
        );
        let (name, modes) = &tree.groups[0];
        assert_eq!(name, "modes");
        let m = &modes.datasets[0];
        assert_eq!((m.name.as_str(), m.units.as_str()), ("m", "rad/s"));
        let TreeData::Floats {
            shape,
            values: read,
        } = &m.data
        else {
            panic!("floats expected: {m:?}")
        };
        assert_eq!(shape, &vec![2, 3]);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(read), bits(&values));
        assert_eq!(
            modes.datasets[1].data,
            TreeData::Strings(vec!["a".into(), "b c".into()])
        );
        assert_eq!(modes.datasets[1].units, "1");
    }
}
