//! The built-in registry: the ILNN and the built-in baselines ([`crate::config::baselines_config`]'s list).

use std::sync::Arc;

use crate::config::baselines_config::builtin_baselines;
use crate::controllers::baseline_entry::BaselineEntry;
use crate::controllers::ilnn_entry::IlnnEntry;
use crate::controllers::registry::{ControllerEntry, Registry};

macro_rules! declare_entries {
    ($( $(#[$doc:meta])* $konst:ident, $section:ident: $ty:ty; )*) => {
        impl Registry {
            /// The ILNN and the built-in baselines, in the default order of a comparison.
            pub fn builtin() -> Self {
                let entries: Vec<Arc<dyn ControllerEntry>> = vec![
                    Arc::new(IlnnEntry),
                    $( Arc::new(BaselineEntry::<$ty>::builtin(
                        stringify!($section),
                        |b| &b.$section,
                        |b| &mut b.$section,
                    )), )*
                ];
                Registry::from_entries(entries)
            }
        }
    };
}

builtin_baselines!(declare_entries);

impl Default for Registry {
    fn default() -> Self {
        Self::builtin()
    }
}
